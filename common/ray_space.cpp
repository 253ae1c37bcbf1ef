#include "common/ray_space.h"

#include <algorithm>
#include <limits>

#include "common/check.h"

namespace rc5d {

glm::dvec3 DirectionFace::direction(double u, double v) const {
    glm::dvec3 d(0.0);
    d[axis()] = sign();
    d[u_axis()] = u;
    d[v_axis()] = v;
    return d;
}

DirectionCoordinates direction_coordinates(const glm::vec3& d) {
    const int a = largest_axis(std::abs(d.x), std::abs(d.y), std::abs(d.z));
    DirectionCoordinates out;
    out.face = DirectionFace{2 * a + (d[a] < 0.0f ? 1 : 0)};
    const double m = std::abs(double(d[a]));
    if (m == 0.0) return out;  // no direction: +X, (0, 0)
    // |d[b]| <= |d[a]|, and division rounds monotonically, so |u| <= 1.
    out.u = double(d[(a + 1) % 3]) / m;
    out.v = double(d[(a + 2) % 3]) / m;
    return out;
}

// Cell5D ---------------------------------------------------------------------------

Cell5D Cell5D::root(DirectionFace face, const glm::dvec3& lo, const glm::dvec3& hi) {
    RC5D_CHECK(face.face >= 0 && face.face < 6);
    RC5D_CHECK(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z);
    Cell5D cell;
    cell.face = face;
    cell.lo = lo;
    cell.hi = hi;
    return cell;
}

double Cell5D::lower(Dim dim) const {
    switch (dim) {
        case Dim::kU:
            return u0;
        case Dim::kV:
            return v0;
        default:
            return lo[int(dim)];
    }
}

double Cell5D::upper(Dim dim) const {
    switch (dim) {
        case Dim::kU:
            return u1;
        case Dim::kV:
            return v1;
        default:
            return hi[int(dim)];
    }
}

namespace {

// Half open, closed where the interval reaches its root's upper bound.
bool in_interval(double x, double lo, double hi, DyadicInterval where) {
    return x >= lo && (x < hi || (where.is_last() && x == hi));
}

// Exact while the bounds are dyadic fractions of a root of similar
// magnitude; deterministic always (halving is exact, one rounding in the sum).
double midpoint(double lo, double hi) { return lo * 0.5 + hi * 0.5; }

}  // namespace

bool Cell5D::contains(const glm::dvec3& origin, const DirectionCoordinates& d) const {
    if (d.face != face) return false;
    for (int k = 0; k < 3; ++k) {
        if (!in_interval(origin[k], lo[k], hi[k], address[k])) return false;
    }
    return in_interval(d.u, u0, u1, address[int(Dim::kU)]) &&
           in_interval(d.v, v0, v1, address[int(Dim::kV)]);
}

bool Cell5D::contains(const Ray& ray) const {
    return contains(glm::dvec3(ray.org), direction_coordinates(ray.dir));
}

Cell5D::ExitSides Cell5D::exit_sides() const {
    ExitSides out;
    const auto add = [&](int axis, bool high) {
        out.sides[std::size_t(out.count++)] = {axis, high};
    };
    // Every ray of the cell moves towards +sign along the face's axis.
    add(face.axis(), !face.negative());
    // u = d[b] / |d[a]|: its sign is the sign of d[b], whatever the face's.
    if (u1 > 0.0) add(face.u_axis(), true);
    if (u0 < 0.0) add(face.u_axis(), false);
    if (v1 > 0.0) add(face.v_axis(), true);
    if (v0 < 0.0) add(face.v_axis(), false);
    return out;
}

bool Cell5D::can_split(Dim dim) const {
    const double l = lower(dim), u = upper(dim), m = midpoint(l, u);
    return address[int(dim)].level < kMaxDyadicLevel && l < m && m < u;
}

std::array<Cell5D, 2> Cell5D::split(Dim dim) const {
    RC5D_CHECK(can_split(dim));
    const int k = int(dim);
    const double m = midpoint(lower(dim), upper(dim));
    std::array<Cell5D, 2> halves{*this, *this};
    for (int side = 0; side < 2; ++side) {
        Cell5D& c = halves[std::size_t(side)];
        c.address[std::size_t(k)].level += 1;
        c.address[std::size_t(k)].index = address[std::size_t(k)].index * 2 + std::uint64_t(side);
        double& bound = side == 0 ? (dim == Dim::kU   ? c.u1
                                     : dim == Dim::kV ? c.v1
                                                      : c.hi[k])
                                  : (dim == Dim::kU   ? c.u0
                                     : dim == Dim::kV ? c.v0
                                                      : c.lo[k]);
        bound = m;
    }
    return halves;
}

// Entry into a box -----------------------------------------------------------------

std::optional<BoxEntry> enter_box(const Ray& ray, const Aabb& box) {
    if (box.contains(ray.org)) return BoxEntry{ray, 0.0f};
    double tnear = ray.tmin, tfar = ray.tmax;
    for (int k = 0; k < 3; ++k) {
        const double o = ray.org[k], d = ray.dir[k];
        if (d == 0.0) {
            if (o < box.lo[k] || o > box.hi[k]) return std::nullopt;
            continue;
        }
        double t0 = (double(box.lo[k]) - o) / d;
        double t1 = (double(box.hi[k]) - o) / d;
        if (t0 > t1) std::swap(t0, t1);
        tnear = std::max(tnear, t0);
        tfar = std::min(tfar, t1);
    }
    // (!(<=) also refuses NaN, from a NaN origin or direction.)
    if (!(tnear <= tfar)) return std::nullopt;
    BoxEntry entry;
    entry.ray = ray;
    for (int k = 0; k < 3; ++k) {
        const double p = double(ray.org[k]) + tnear * double(ray.dir[k]);
        // Rounding to float keeps a value between two floats between them.
        entry.ray.org[k] = float(std::clamp(p, double(box.lo[k]), double(box.hi[k])));
    }
    entry.t_offset = float(tnear);
    entry.ray.tmin = 0.0f;
    entry.ray.tmax = ray.tmax == std::numeric_limits<float>::infinity()
                         ? ray.tmax
                         : std::max(0.0f, float(double(ray.tmax) - tnear));
    return entry;
}

}  // namespace rc5d
