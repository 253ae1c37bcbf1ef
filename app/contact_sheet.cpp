#include "app/contact_sheet.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace rc5d::app {

namespace {

// The font ---------------------------------------------------------------------

// 5 x 7 glyphs, one string of 7 rows of 5 pixels each ('#' set).
struct Glyph {
    char c;
    const char* rows;  // 35 characters
};

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;
constexpr int kAdvance = kGlyphWidth + 1, kLineHeight = kGlyphHeight + 3;

constexpr std::array<Glyph, 50> kGlyphs = {{
    {'0', ".###.#...##..###.#.###..##...#.###."}, {'1', "..#...##....#....#....#....#...###."},
    {'2', ".###.#...#....#...#...#...#...#####"}, {'3', "#####...#...#.....#.....##...#.###."},
    {'4', "...#...##..#.#.#..#.#####...#....#."}, {'5', "######....####.....#....##...#.###."},
    {'6', "..##..#...#....####.#...##...#.###."}, {'7', "#####....#...#...#...#....#....#..."},
    {'8', ".###.#...##...#.###.#...##...#.###."}, {'9', ".###.#...##...#.####....#...#..##.."},
    {'A', ".###.#...##...#######...##...##...#"}, {'B', "####.#...##...#####.#...##...#####."},
    {'C', ".###.#...##....#....#....#...#.###."}, {'D', "###..#..#.#...##...##...##..#.###.."},
    {'E', "######....#....####.#....#....#####"}, {'F', "######....#....####.#....#....#...."},
    {'G', ".###.#...##....#.####...##...#.####"}, {'H', "#...##...##...#######...##...##...#"},
    {'I', ".###...#....#....#....#....#...###."}, {'J', "..###...#....#....#....#.#..#..##.."},
    {'K', "#...##..#.#.#..##...#.#..#..#.#...#"}, {'L', "#....#....#....#....#....#....#####"},
    {'M', "#...###.###.#.##.#.##...##...##...#"}, {'N', "#...##...###..##.#.##..###...##...#"},
    {'O', ".###.#...##...##...##...##...#.###."}, {'P', "####.#...##...#####.#....#....#...."},
    {'Q', ".###.#...##...##...##.#.##..#..##.#"}, {'R', "####.#...##...#####.#.#..#..#.#...#"},
    {'S', ".#####....#.....###.....#....#####."}, {'T', "#####..#....#....#....#....#....#.."},
    {'U', "#...##...##...##...##...##...#.###."}, {'V', "#...##...##...##...##...#.#.#...#.."},
    {'W', "#...##...##...##.#.##.#.##.#.#.#.#."}, {'X', "#...##...#.#.#...#...#.#.#...##...#"},
    {'Y', "#...##...#.#.#...#....#....#....#.."}, {'Z', "#####....#...#...#...#...#....#####"},
    {'+', ".......#....#..#####..#....#......."}, {'-', "...............#####..............."},
    {'.', "..........................##...##.."}, {',', ".....................##....#...#..."},
    {'=', "..........#####.....#####.........."}, {'(', "...#...#...#....#....#.....#.....#."},
    {')', ".#.....#.....#....#....#...#...#..."}, {':', "......##...##........##...##......."},
    {'/', ".........#...#...#...#...#........."}, {'[', ".###..#....#....#....#....#....###."},
    {']', ".###....#....#....#....#....#..###."}, {'x', "..........#...#.#.#...#...#.#.#...#"},
    {'?', ".###.#...#....#...#...#.........#.."}, {' ', "..................................."},
}};

// Lower case letters draw as capitals, but for the 'x' of sizes ("64x64").
const Glyph& glyph(char c) {
    if (c >= 'a' && c <= 'z' && c != 'x') c = char(c - 'a' + 'A');
    for (const Glyph& g : kGlyphs) {
        if (g.c == c) return g;
    }
    return glyph('?');
}

// Layout -------------------------------------------------------------------------

constexpr int kMargin = 6;  // around the sheet and between tiles
constexpr tracer::Rgb kBackground{40, 40, 48};
constexpr tracer::Rgb kText{230, 230, 230};
constexpr tracer::Rgb kTitle{255, 210, 120};

int rows_of(std::size_t tiles, int columns) {
    return int((tiles + std::size_t(columns) - 1) / std::size_t(columns));
}

// The buffer scaled to a side x side square, nearest pixel.
void draw_picture(tracer::Image& image, int x0, int y0, const raster::ItemBuffer& buffer,
                  int side) {
    if (buffer.width <= 0 || buffer.height <= 0) return;
    for (int y = 0; y < side; ++y) {
        const int j = int(std::int64_t(y) * buffer.height / side);
        for (int x = 0; x < side; ++x) {
            const int i = int(std::int64_t(x) * buffer.width / side);
            if (x0 + x < image.width && y0 + y < image.height) {
                image.at(x0 + x, y0 + y) = tracer::id_colour(buffer.id_at(i, j));
            }
        }
    }
}

}  // namespace

void draw_text(tracer::Image& image, int x, int y, std::string_view text, tracer::Rgb colour,
               int scale) {
    for (const char c : text) {
        const Glyph& g = glyph(c);
        for (int row = 0; row < kGlyphHeight; ++row) {
            for (int col = 0; col < kGlyphWidth; ++col) {
                if (g.rows[row * kGlyphWidth + col] != '#') continue;
                for (int dy = 0; dy < scale; ++dy) {
                    for (int dx = 0; dx < scale; ++dx) {
                        const int px = x + col * scale + dx, py = y + row * scale + dy;
                        if (px >= 0 && py >= 0 && px < image.width && py < image.height) {
                            image.at(px, py) = colour;
                        }
                    }
                }
            }
        }
        x += kAdvance * scale;
    }
}

tracer::Image draw_contact_sheet(const std::vector<std::string>& header,
                                 const std::vector<SheetGroup>& groups, const SheetLayout& layout) {
    const int tile_width = layout.picture_side + kMargin;
    const int tile_height = layout.picture_side + 2 + layout.label_lines * kLineHeight + kMargin;
    // Where each group goes: bands of groups side by side.
    struct Placed {
        int x, y, columns;
    };
    std::vector<Placed> placed;
    int width = 0, band_top = kMargin + int(header.size()) * kLineHeight, band_height = 0;
    int x = kMargin;
    for (const SheetGroup& g : groups) {
        const int columns = g.columns > 0 ? g.columns : layout.columns;
        int slots = 0;
        for (std::size_t k = 0; k < g.tiles.size(); ++k) {
            slots = std::max(slots, (g.tiles[k].slot >= 0 ? g.tiles[k].slot : int(k)) + 1);
        }
        if (!g.beside_previous || placed.empty()) {
            band_top += band_height;
            band_height = 0;
            x = kMargin;
        }
        placed.push_back({x, band_top + kMargin, columns});
        const int group_width =
            std::max(columns * tile_width, int(g.title.size()) * kAdvance + kMargin);
        x += group_width + 2 * kMargin;
        width = std::max(width, x);
        band_height = std::max(band_height, kMargin + kLineHeight +
                                                rows_of(std::size_t(slots), columns) * tile_height);
    }
    const int height = band_top + band_height + kMargin;
    width = std::max(width, kMargin + layout.columns * tile_width);
    for (const std::string& line : header) {
        width = std::max(width, 2 * kMargin + int(line.size()) * kAdvance);
    }
    tracer::Image image(width, height);
    std::fill(image.pixels.begin(), image.pixels.end(), kBackground);

    int y = kMargin;
    for (const std::string& line : header) {
        draw_text(image, kMargin, y, line, kText);
        y += kLineHeight;
    }
    for (std::size_t n = 0; n < groups.size(); ++n) {
        const SheetGroup& g = groups[n];
        const Placed& at = placed[n];
        draw_text(image, at.x, at.y, g.title, kTitle);
        const int top = at.y + kLineHeight;
        for (std::size_t k = 0; k < g.tiles.size(); ++k) {
            const int slot = g.tiles[k].slot >= 0 ? g.tiles[k].slot : int(k);
            const int x0 = at.x + (slot % at.columns) * tile_width;
            const int y0 = top + (slot / at.columns) * tile_height;
            draw_picture(image, x0, y0, g.tiles[k].buffer, layout.picture_side);
            int ly = y0 + layout.picture_side + 2;
            for (int line = 0; line < layout.label_lines; ++line) {
                if (std::size_t(line) < g.tiles[k].label.size()) {
                    draw_text(image, x0, ly, g.tiles[k].label[std::size_t(line)], kText);
                }
                ly += kLineHeight;
            }
        }
    }
    return image;
}

}  // namespace rc5d::app
