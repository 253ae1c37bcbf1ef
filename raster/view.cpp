#include "raster/view.h"

#include <cmath>

#include "common/check.h"

namespace rc5d::raster {

namespace {

void check_viewport(int width, int height) {
    RC5D_CHECK(width >= 1 && width <= kMaxViewportSize);
    RC5D_CHECK(height >= 1 && height <= kMaxViewportSize);
}

// Sets row `r` of the matrix (glm is column-major: m[column][row]).
void set_row(glm::dmat4& m, int r, const glm::dvec3& coefficients, double constant) {
    for (int k = 0; k < 3; ++k) m[k][r] = coefficients[k];
    m[3][r] = constant;
}

glm::dvec3 unit(int axis) {
    glm::dvec3 e(0.0);
    e[axis] = 1.0;
    return e;
}

}  // namespace

View PointSampleView::view(int width, int height) const {
    check_viewport(width, height);
    RC5D_CHECK(u1 > u0 && v1 > v0 && near > 0.0 && far > near);
    const int a = face.axis(), b = face.u_axis(), c = face.v_axis();
    const double s = face.sign();
    // In terms of rel = X - origin: t = s rel[a] (depth along the axis),
    // u = rel[b] / t, v = rel[c] / t. x_ndc maps u0..u1 to -1..1; y_ndc maps
    // v0 (row 0, the top) to +1 and v1 to -1.
    const glm::dvec3 t_row = s * unit(a);
    const glm::dvec3 x_row = (2.0 * unit(b) - (u0 + u1) * t_row) / (u1 - u0);
    const glm::dvec3 y_row = -(2.0 * unit(c) - (v0 + v1) * t_row) / (v1 - v0);
    const glm::dvec3 z_row = (far + near) / (far - near) * t_row;
    const double z_constant = -2.0 * far * near / (far - near);
    View view;
    view.width = width;
    view.height = height;
    view.world_to_clip = glm::dmat4(0.0);
    // Each row applies to rel = X - origin; fold the origin into the constant.
    set_row(view.world_to_clip, 0, x_row, -glm::dot(x_row, origin));
    set_row(view.world_to_clip, 1, y_row, -glm::dot(y_row, origin));
    set_row(view.world_to_clip, 2, z_row, z_constant - glm::dot(z_row, origin));
    set_row(view.world_to_clip, 3, t_row, -glm::dot(t_row, origin));
    return view;
}

Ray PointSampleView::pixel_ray(int i, int j, int width, int height) const {
    const double u = u0 + (i + 0.5) * (u1 - u0) / width;
    const double v = v0 + (j + 0.5) * (v1 - v0) / height;
    Ray ray;
    ray.org = glm::vec3(origin);
    ray.dir = glm::vec3(face.direction(u, v));
    ray.tmin = static_cast<float>(near);
    ray.tmax = static_cast<float>(far);
    return ray;
}

View AreaSampleView::view(int width, int height) const {
    check_viewport(width, height);
    const glm::dvec3 d = face.direction(u, v);
    const int n = normal_axis, p = (n + 1) % 3, q = (n + 2) % 3;
    // The rays must leave the box through this face (DESIGN.md: directions
    // parallel to a face are never sampled on it).
    RC5D_CHECK((high_side ? d[n] : -d[n]) > 0.0 && far > 0.0);
    RC5D_CHECK(box_hi[p] > box_lo[p] && box_hi[q] > box_lo[q]);
    const double plane = high_side ? box_hi[n] : box_lo[n];
    // X = F + t d with F on the rectangle: t = (X[n] - plane) / d[n], and
    // the rectangle's fractional coordinates s1, s2 of F = X - t d.
    const glm::dvec3 t_row = unit(n) / d[n];
    const double t_constant = -plane / d[n];
    const double ext_p = box_hi[p] - box_lo[p], ext_q = box_hi[q] - box_lo[q];
    const glm::dvec3 s1_row = (unit(p) - d[p] * t_row) / ext_p;
    const double s1_constant = (-d[p] * t_constant - box_lo[p]) / ext_p;
    const glm::dvec3 s2_row = (unit(q) - d[q] * t_row) / ext_q;
    const double s2_constant = (-d[q] * t_constant - box_lo[q]) / ext_q;
    View view;
    view.width = width;
    view.height = height;
    view.world_to_clip = glm::dmat4(0.0);
    // x_ndc = 2 s1 - 1, y_ndc = 1 - 2 s2 (row 0 at s2 = 0), z_ndc = 2 t / far - 1.
    set_row(view.world_to_clip, 0, 2.0 * s1_row, 2.0 * s1_constant - 1.0);
    set_row(view.world_to_clip, 1, -2.0 * s2_row, 1.0 - 2.0 * s2_constant);
    set_row(view.world_to_clip, 2, 2.0 / far * t_row, 2.0 / far * t_constant - 1.0);
    set_row(view.world_to_clip, 3, glm::dvec3(0.0), 1.0);
    return view;
}

Ray AreaSampleView::pixel_ray(int i, int j, int width, int height) const {
    const int n = normal_axis, p = (n + 1) % 3, q = (n + 2) % 3;
    glm::dvec3 origin(0.0);
    origin[n] = high_side ? box_hi[n] : box_lo[n];
    origin[p] = box_lo[p] + (i + 0.5) / width * (box_hi[p] - box_lo[p]);
    origin[q] = box_lo[q] + (j + 0.5) / height * (box_hi[q] - box_lo[q]);
    Ray ray;
    ray.org = glm::vec3(origin);
    ray.dir = glm::vec3(face.direction(u, v));
    ray.tmin = 0.0f;
    ray.tmax = static_cast<float>(far);
    return ray;
}

View View::window(int wx0, int wy0, int w, int h) const {
    check_viewport(w, h);
    RC5D_CHECK(wx0 >= 0 && wy0 >= 0 && wx0 + w <= width && wy0 + h <= height);
    View out = *this;
    out.frame_width = full_width();
    out.frame_height = full_height();
    out.x0 = x0 + wx0;
    out.y0 = y0 + wy0;
    out.width = w;
    out.height = h;
    return out;
}

View camera_view(const scene::PinholeCamera& camera, double near, double far) {
    check_viewport(camera.width(), camera.height());
    View view;
    view.width = camera.width();
    view.height = camera.height();
    view.world_to_clip = camera.world_to_clip(near, far);
    return view;
}

}  // namespace rc5d::raster
