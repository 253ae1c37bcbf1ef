#include "raster/gl_item_drawer.h"

#include <cstddef>
#include <string_view>

#include "common/error.h"

namespace rc5d::raster {

namespace {

// The id travels as a flat integer attribute: every corner carries it, so
// the provoking vertex does not matter.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in uint id;
uniform mat4 world_to_clip;
flat out uint item;
void main() {
    gl_Position = world_to_clip * vec4(position, 1.0);
    item = id;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
flat in uint item;
layout(location = 0) out uint id;
void main() { id = item; }
)";

bool has_extension(const detail::GlFunctions& gl, std::string_view name) {
    GLint count = 0;
    gl.GetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint k = 0; k < count; ++k) {
        const auto* e = reinterpret_cast<const char*>(gl.GetStringi(GL_EXTENSIONS, GLuint(k)));
        if (e != nullptr && name == e) return true;
    }
    return false;
}

}  // namespace

GlItemDrawer::GlItemDrawer(GlDepth depth, ProcLoader loader, std::string backend)
    : depth_(depth), backend_(std::move(backend)) {
#define RC5D_GL_LOAD(type, name)                                                             \
    gl_.name = reinterpret_cast<type>(loader("gl" #name));                                   \
    if (gl_.name == nullptr) {                                                               \
        throw_failure(backend_, "the OpenGL context lacks gl" #name " (OpenGL 3.3 needed)"); \
    }
    RC5D_GL_FUNCTIONS(RC5D_GL_LOAD)
#undef RC5D_GL_LOAD

    GLint major = 0, minor = 0;
    gl_.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl_.GetIntegerv(GL_MINOR_VERSION, &minor);
    const auto* renderer = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
    description_ = std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
    if (major * 10 + minor < 33) {
        throw_failure(backend_, "OpenGL 3.3 is needed, the context has " + description_);
    }
    if (major * 10 + minor >= 45 || has_extension(gl_, "GL_ARB_clip_control")) {
        gl_.ClipControl = reinterpret_cast<PFNGLCLIPCONTROLPROC>(loader("glClipControl"));
    }
    if (depth_ == GlDepth::k32f && gl_.ClipControl == nullptr) {
        throw_failure(backend_,
                      "--gl-depth 32f needs clip control (OpenGL 4.5 or "
                      "ARB_clip_control), the context has " +
                          description_);
    }

    auto compile = [&](GLenum kind, const char* source) {
        const GLuint shader = gl_.CreateShader(kind);
        gl_.ShaderSource(shader, 1, &source, nullptr);
        gl_.CompileShader(shader);
        GLint ok = 0;
        gl_.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[1024] = {};
            gl_.GetShaderInfoLog(shader, sizeof log, nullptr, log);
            throw_failure(backend_, std::string("cannot compile the item shader: ") + log);
        }
        return shader;
    };
    const GLuint vertex = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fragment = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program_ = gl_.CreateProgram();
    gl_.AttachShader(program_, vertex);
    gl_.AttachShader(program_, fragment);
    gl_.LinkProgram(program_);
    gl_.DeleteShader(vertex);
    gl_.DeleteShader(fragment);
    GLint linked = 0;
    gl_.GetProgramiv(program_, GL_LINK_STATUS, &linked);
    if (!linked) {
        char log[1024] = {};
        gl_.GetProgramInfoLog(program_, sizeof log, nullptr, log);
        throw_failure(backend_, std::string("cannot link the item shader: ") + log);
    }
    matrix_location_ = gl_.GetUniformLocation(program_, "world_to_clip");

    gl_.GenVertexArrays(1, &vertex_array_);
    gl_.BindVertexArray(vertex_array_);
    gl_.GenBuffers(1, &vertex_buffer_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, vertex_buffer_);
    gl_.EnableVertexAttribArray(0);
    gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                            reinterpret_cast<const void*>(offsetof(Vertex, position)));
    gl_.EnableVertexAttribArray(1);
    gl_.VertexAttribIPointer(1, 1, GL_UNSIGNED_INT, sizeof(Vertex),
                             reinterpret_cast<const void*>(offsetof(Vertex, id)));

    gl_.GenFramebuffers(1, &framebuffer_);
    gl_.GenRenderbuffers(1, &id_buffer_);
    gl_.GenRenderbuffers(1, &depth_buffer_);
    check_error("setting up");
}

void GlItemDrawer::resize_framebuffer(int width, int height) {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    if (width == width_ && height == height_) return;
    gl_.BindRenderbuffer(GL_RENDERBUFFER, id_buffer_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_R32UI, width, height);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, depth_buffer_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER,
                            depth_ == GlDepth::k32f ? GL_DEPTH_COMPONENT32F : GL_DEPTH_COMPONENT24,
                            width, height);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, id_buffer_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                depth_buffer_);
    const GLenum attachment = GL_COLOR_ATTACHMENT0;
    gl_.DrawBuffers(1, &attachment);
    gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
    if (const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
        status != GL_FRAMEBUFFER_COMPLETE) {
        throw_failure(backend_, "the item framebuffer (R32UI, depth " +
                                    std::string(gl_depth_name(depth_)) +
                                    ") is incomplete: status " + std::to_string(status));
    }
    width_ = width;
    height_ = height;
}

void GlItemDrawer::check_error(const char* what) const {
    if (const GLenum error = gl_.GetError(); error != GL_NO_ERROR) {
        throw_failure(backend_, "OpenGL error " + std::to_string(error) + " while " + what);
    }
}

void GlItemDrawer::draw(const ItemSet& items, const View& view, ItemBuffer& out) {
    const int w = view.width, h = view.height;
    const std::size_t n = items.size();
    vertices_.resize(n * 3);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t at = items.by_id()[k];
        const std::uint32_t id = items.ids()[at];
        for (int c = 0; c < 3; ++c) {
            Vertex& v = vertices_[k * 3 + std::size_t(c)];
            for (int axis = 0; axis < 3; ++axis) v.position[axis] = items.corner(c, axis)[at];
            v.id = id;
        }
    }

    // Column-major, as glm keeps it; the reversed depth row formed in double
    // (SoftRenderer's ViewConstants does the same), so that w - z does not
    // cancel in float. The y row is negated (exactly): OpenGL's window y then
    // runs down the picture as our rows do, so framebuffer row 0 is our row 0
    // and the rasteriser's fill rule (llvmpipe's, like SoftRenderer's, gives
    // a pixel centre on a horizontal edge to the triangle below it in that
    // frame) and its snapping see the very positions SoftRenderer does. In
    // GL's own y-up frame the pixels on shared horizontal edges would go to
    // the other triangle.
    const glm::dmat4& clip = view.world_to_clip;
    float matrix[16];
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) matrix[c * 4 + r] = static_cast<float>(clip[c][r]);
        matrix[c * 4 + 1] = -matrix[c * 4 + 1];
        if (depth_ == GlDepth::k32f) {
            matrix[c * 4 + 2] = static_cast<float>(0.5 * (clip[c][3] - clip[c][2]));
        }
    }

    // A window (View::window) offsets the frame's viewport: with y negated
    // above, GL's window y runs down the picture, so the window's corner
    // (x0, y0) moves to the framebuffer's origin.
    resize_framebuffer(w, h);
    gl_.Viewport(-view.x0, -view.y0, view.full_width(), view.full_height());
    for (GLenum off : {GL_BLEND, GL_CULL_FACE, GL_DITHER, GL_MULTISAMPLE, GL_SCISSOR_TEST,
                       GL_STENCIL_TEST, GL_POLYGON_OFFSET_FILL, GL_DEPTH_CLAMP,
                       GL_SAMPLE_ALPHA_TO_COVERAGE, GL_RASTERIZER_DISCARD}) {
        gl_.Disable(off);
    }
    gl_.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    gl_.Enable(GL_DEPTH_TEST);
    gl_.DepthMask(GL_TRUE);
    gl_.DepthRange(0.0, 1.0);
    gl_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    const bool reversed = depth_ == GlDepth::k32f;
    if (gl_.ClipControl != nullptr) {
        gl_.ClipControl(GL_LOWER_LEFT, reversed ? GL_ZERO_TO_ONE : GL_NEGATIVE_ONE_TO_ONE);
    }
    gl_.DepthFunc(reversed ? GL_GREATER : GL_LESS);
    const GLuint no_item[4] = {kNoItem, 0, 0, 0};
    const GLfloat clear_depth = reversed ? 0.0f : 1.0f;
    gl_.ClearBufferuiv(GL_COLOR, 0, no_item);
    gl_.ClearBufferfv(GL_DEPTH, 0, &clear_depth);

    if (n > 0) {
        gl_.UseProgram(program_);
        gl_.UniformMatrix4fv(matrix_location_, 1, GL_FALSE, matrix);
        gl_.BindVertexArray(vertex_array_);
        gl_.BindBuffer(GL_ARRAY_BUFFER, vertex_buffer_);
        gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices_.size() * sizeof(Vertex)),
                       vertices_.data(), GL_STREAM_DRAW);
        gl_.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * n));
    }

    const std::size_t pixels = std::size_t(w) * std::size_t(h);
    out.width = w;
    out.height = h;
    out.ids.resize(pixels);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl_.ReadPixels(0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, out.ids.data());
    if (out.with_depth) {
        depths_.resize(pixels);
        gl_.ReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depths_.data());
    }
    check_error("rendering");

    // ItemBuffer's depth is the classic window depth, 1 where empty.
    out.depth.resize(out.with_depth ? pixels : 0);
    for (std::size_t p = 0; p < out.depth.size(); ++p) {
        out.depth[p] = reversed ? 1.0f - depths_[p] : depths_[p];
    }
}

}  // namespace rc5d::raster
