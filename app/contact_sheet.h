// A contact sheet: small false-colour pictures laid out in rows, each with a
// label under it in a built-in 5x7 bitmap font, so that a person can see
// what a command sampled (the `cell` command's --sheet).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "raster/item_buffer.h"
#include "tracer/image.h"

namespace rc5d::app {

// One picture of the sheet and the lines under it (upper case letters,
// digits, space and + - . , = ( ) : / [ ] x; anything else draws as '?').
struct SheetTile {
    raster::ItemBuffer buffer;  // ids only; a colour per id, black where empty
    std::vector<std::string> label;
    // Where in its group's grid, row-major from the top left; -1: after the
    // previous tile.
    int slot = -1;
};

// A grid of tiles under a line of its title. A group starts a new band of
// rows below the previous ones, or sits to the right of the previous group
// in its band.
struct SheetGroup {
    std::string title;
    std::vector<SheetTile> tiles;
    int columns = 0;  // 0: SheetLayout::columns
    bool beside_previous = false;
};

struct SheetLayout {
    int columns = 8;         // tiles per row of a group that does not say
    int picture_side = 128;  // each buffer scaled (nearest pixel) to this square
    int label_lines = 2;     // lines under each picture
};

// The sheet: `header` lines on top, then the groups, each picture scaled to
// layout.picture_side pixels square with its label lines under it.
[[nodiscard]] tracer::Image draw_contact_sheet(const std::vector<std::string>& header,
                                               const std::vector<SheetGroup>& groups,
                                               const SheetLayout& layout = {});

// Draws `text` with its top left corner at (x, y), each font pixel `scale`
// image pixels, clipped to the image.
void draw_text(tracer::Image& image, int x, int y, std::string_view text, tracer::Rgb colour,
               int scale = 1);

}  // namespace rc5d::app
