// `rooms`: the project's own procedural test scene (`rc5d-cpu gen rooms`).
//
// A deterministic interior in the spirit of the paper's "roomsbig": a grid of
// rooms with walls, floors and ceilings, doorways between neighbours, furniture
// made of boxes, and tessellated curved objects (columns, lamps, vases), so
// that most of the scene is hidden from most places. Metres, Z up, like the
// shared OpenArena maps. The same config gives the same triangles, in the same
// order, on every machine (no std:: random distributions, whose output is
// implementation-defined).
#pragma once

#include <cstdint>
#include <vector>

#include "scene/scene.h"
#include "scene/views.h"

namespace rc5d::scene {

// The ranges generate_rooms accepts.
inline constexpr int kMaxRoomsPerSide = 64;
inline constexpr int kMinDetail = 1;
inline constexpr int kMaxDetail = 8;

struct RoomsConfig {
    int rooms_x = 4;         // rooms along X (--rooms NxM: N)
    int rooms_y = 4;         // rooms along Y (--rooms NxM: M)
    std::uint64_t seed = 1;  // furniture, doorways and viewpoints (--seed)
    int detail = 2;          // tessellation of curved objects, 1 (coarse) .. 8 (--detail)
};

struct RoomsScene {
    Scene scene;
    // Eye-height viewpoints inside the rooms, looking along the room or
    // through a doorway; a few per room.
    std::vector<Viewpoint> views;
};

// Throws kBadInput naming the option when the config is out of range
// (rooms 1..64 each way, detail 1..8).
[[nodiscard]] RoomsScene generate_rooms(const RoomsConfig& config);

}  // namespace rc5d::scene
