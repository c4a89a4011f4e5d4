#include "gl/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/error.h"
#include "gl/context.h"

namespace mv {

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "uploaded as a packed vec3");
static_assert(sizeof(Eigen::Vector2f) == 2 * sizeof(float), "uploaded as a packed vec2");

namespace {

[[noreturn]] void fail(const std::string& what) { throw InputError("<gl>", "", what); }

// ---------------------------------------------------------------- shaders

constexpr const char* kHeader = R"(#version 330 core
uniform mat4 clip_from_world;
uniform vec2 viewport_size;  // pixels
)";

// Expands segment a-b (clip space) into corner `corner` (0..5) of a screen-space
// rectangle `width` pixels wide with square caps of width / 2. The segment is clipped
// to the near plane first, because the perspective divide of a point behind the eye
// would flip the rectangle. Returns a point outside the clip volume when nothing of the
// segment is in front of the eye.
constexpr const char* kSegment = R"(
const int kEnd[6] = int[6](0, 1, 1, 0, 1, 0);
const float kSide[6] = float[6](-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
vec4 expand_segment(vec4 a, vec4 b, float width, int corner) {
  float da = a.z + a.w, db = b.z + b.w;
  if (da < 0.0 && db < 0.0) return vec4(0.0, 0.0, 2.0, 1.0);
  if (da < 0.0) a = mix(a, b, da / (da - db));
  else if (db < 0.0) b = mix(b, a, db / (db - da));
  vec2 sa = (a.xy / a.w * 0.5 + 0.5) * viewport_size;
  vec2 sb = (b.xy / b.w * 0.5 + 0.5) * viewport_size;
  vec2 d = sb - sa;
  float len = length(d);
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-dir.y, dir.x);
  int e = kEnd[corner];
  vec4 p = e == 0 ? a : b;
  vec2 s = (e == 0 ? sa - dir * (0.5 * width) : sb + dir * (0.5 * width)) + n * (kSide[corner] * 0.5 * width);
  return vec4((s / viewport_size * 2.0 - 1.0) * p.w, p.z, p.w);
}
)";

constexpr const char* kLineVs = R"(
layout(location = 0) in vec3 a;
layout(location = 1) in vec3 b;
layout(location = 2) in vec4 color;
layout(location = 3) in float width;
flat out vec4 v_color;
void main() {
  gl_Position = expand_segment(clip_from_world * vec4(a, 1.0), clip_from_world * vec4(b, 1.0), width, gl_VertexID);
  v_color = color;
}
)";

constexpr const char* kOutlineVs = R"(
layout(location = 0) in vec3 c0;
layout(location = 1) in vec3 c1;
layout(location = 2) in vec3 c2;
layout(location = 3) in vec3 c3;
layout(location = 4) in vec4 color;
uniform float width;
flat out vec4 v_color;
void main() {
  vec3 c[4] = vec3[4](c0, c1, c2, c3);
  int edge = gl_VertexID / 6;
  gl_Position = expand_segment(clip_from_world * vec4(c[edge], 1.0), clip_from_world * vec4(c[(edge + 1) % 4], 1.0),
                               width, gl_VertexID % 6);
  v_color = color;
}
)";

// CORNERS is 3 (triangles, 3 vertices an instance) or 4 (quads as 012 + 023, 6).
constexpr const char* kPolygonVs = R"(
layout(location = 0) in vec3 c0;
layout(location = 1) in vec3 c1;
layout(location = 2) in vec3 c2;
#if CORNERS == 4
layout(location = 3) in vec3 c3;
const int kCorner[6] = int[6](0, 1, 2, 0, 2, 3);
#endif
layout(location = 4) in vec4 color;
flat out vec4 v_color;
void main() {
#if CORNERS == 4
  vec3 c[4] = vec3[4](c0, c1, c2, c3);
  gl_Position = clip_from_world * vec4(c[kCorner[gl_VertexID]], 1.0);
#else
  vec3 c[3] = vec3[3](c0, c1, c2);
  gl_Position = clip_from_world * vec4(c[gl_VertexID], 1.0);
#endif
  v_color = color;
}
)";

// Quads as indexed triangles (6 indices a quad) or, for 1-px outlines, indexed GL lines
// (8 a quad): each corner is transformed once instead of once per expanded vertex, the
// cost that dominates a 250,000-quad range display. The color comes from a buffer
// texture by quad index (the index is the vertex id).
constexpr const char* kIndexedQuadVs = R"(
layout(location = 0) in vec3 p;
uniform samplerBuffer colors;
flat out vec4 v_color;
void main() {
  gl_Position = clip_from_world * vec4(p, 1.0);
  v_color = texelFetch(colors, gl_VertexID / 4);
}
)";

constexpr const char* kPointVs = R"(
layout(location = 0) in vec3 p;
layout(location = 1) in vec4 color;
uniform float size;  // pixels
flat out vec4 v_color;
// One vertex a point, rasterised by GL as a size x size square around it (a point
// sprite; GL_PROGRAM_POINT_SIZE): a sixth of the vertices of two triangles, which is
// what llvmpipe spends its time on with 100k+ lidar points.
void main() {
  vec4 c = clip_from_world * vec4(p, 1.0);
  gl_Position = c.z + c.w < 0.0 ? vec4(0.0, 0.0, 2.0, 1.0) : c;  // behind the eye: clipped away
  gl_PointSize = size;
  v_color = color;
}
)";

constexpr const char* kFlatFs = R"(
flat in vec4 v_color;
out vec4 frag;
void main() { frag = v_color; }
)";

// Texels are image pixel coordinates (centres at integers), hence the + 0.5.
constexpr const char* kTexturedVs = R"(
layout(location = 0) in vec3 p;
layout(location = 1) in vec2 texel;
uniform vec2 image_size;
out vec2 st;
void main() {
  gl_Position = clip_from_world * vec4(p, 1.0);
  st = (texel + 0.5) / image_size;
}
)";

constexpr const char* kTexturedFs = R"(
uniform sampler2D image;
uniform float opacity;
in vec2 st;
out vec4 frag;
void main() {
  vec4 t = texture(image, st);
  frag = vec4(t.rgb, t.a * opacity);
}
)";

GLuint compile(GLenum kind, const std::string& source, const std::string& name) {
  const GLuint shader = glCreateShader(kind);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::array<char, 4096> log{};
    glGetShaderInfoLog(shader, log.size(), nullptr, log.data());
    glDeleteShader(shader);
    fail("shader " + name + " does not compile: " + log.data());
  }
  return shader;
}

struct Program {
  GLuint id = 0;
  GLint clip_from_world = -1, viewport_size = -1, width = -1, size = -1, image_size = -1, image = -1,
        opacity = -1, colors = -1;

  Program(const std::string& name, const std::string& defines, const char* vs_body, const char* fs_body,
          bool segment) {
    const std::string head = std::string(kHeader) + defines;
    const GLuint vs = compile(GL_VERTEX_SHADER, head + (segment ? kSegment : "") + vs_body, name + " (vertex)");
    GLuint fs = 0;
    try {
      fs = compile(GL_FRAGMENT_SHADER, head + fs_body, name + " (fragment)");
    } catch (...) {
      glDeleteShader(vs);
      throw;
    }
    id = glCreateProgram();
    glAttachShader(id, vs);
    glAttachShader(id, fs);
    glLinkProgram(id);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
      std::array<char, 4096> log{};
      glGetProgramInfoLog(id, log.size(), nullptr, log.data());
      glDeleteProgram(id);
      fail("shader " + name + " does not link: " + log.data());
    }
    clip_from_world = glGetUniformLocation(id, "clip_from_world");
    viewport_size = glGetUniformLocation(id, "viewport_size");
    width = glGetUniformLocation(id, "width");
    size = glGetUniformLocation(id, "size");
    image_size = glGetUniformLocation(id, "image_size");
    image = glGetUniformLocation(id, "image");
    opacity = glGetUniformLocation(id, "opacity");
    colors = glGetUniformLocation(id, "colors");
  }
  ~Program() { glDeleteProgram(id); }
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
};

}  // namespace

// ---------------------------------------------------------------- renderer

Viewport fit_viewport(int content_width, int content_height, const Viewport& area) {
  if (content_width <= 0 || content_height <= 0 || area.width <= 0 || area.height <= 0) return area;
  // Compare aspects in integers so equal aspects give the whole area without rounding.
  const long long lhs = static_cast<long long>(content_width) * area.height;
  const long long rhs = static_cast<long long>(content_height) * area.width;
  Viewport v = area;
  if (lhs > rhs) {  // content wider than the area: bars above and below
    v.height = static_cast<int>(std::lround(static_cast<double>(area.width) * content_height / content_width));
    v.y = area.y + (area.height - v.height) / 2;
  } else if (lhs < rhs) {
    v.width = static_cast<int>(std::lround(static_cast<double>(area.height) * content_width / content_height));
    v.x = area.x + (area.width - v.width) / 2;
  }
  return v;
}

struct Renderer::Impl {
  Program line{"line", "", kLineVs, kFlatFs, true};
  Program outline{"quad outline", "", kOutlineVs, kFlatFs, true};
  Program triangle{"triangle", "#define CORNERS 3\n", kPolygonVs, kFlatFs, false};
  Program quad{"filled quad", "#define CORNERS 4\n", kPolygonVs, kFlatFs, false};
  Program point{"point", "", kPointVs, kFlatFs, false};
  Program textured{"textured", "", kTexturedVs, kTexturedFs, false};
  Program indexed_quad{"indexed quad", "", kIndexedQuadVs, kFlatFs, false};
  GLuint vao = 0;
  GLuint color_texture = 0;  // GL_TEXTURE_BUFFER over a streamed buffer of Rgba
  GLint max_texture_buffer = 0;
  // Index patterns depending only on the quad count, grown on demand and kept.
  GLuint triangle_indices = 0, line_indices = 0;
  std::size_t triangle_index_quads = 0, line_index_quads = 0;
  std::vector<GLuint> buffers;  // streamed each frame; reused across frames
  std::size_t next_buffer = 0;
  std::vector<GLuint> textures;  // one per Display::images entry
  std::vector<Eigen::Vector2f> image_sizes;
  GLint max_texture_size = 0;
  Eigen::Vector2f viewport_size;

  Impl() {
    glGenVertexArrays(1, &vao);
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture_size);
    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texture_buffer);
    glGenTextures(1, &color_texture);
    glGenBuffers(1, &triangle_indices);
    glGenBuffers(1, &line_indices);
  }
  ~Impl() {
    glDeleteVertexArrays(1, &vao);
    glDeleteTextures(1, &color_texture);
    glDeleteBuffers(1, &triangle_indices);
    glDeleteBuffers(1, &line_indices);
    if (!buffers.empty()) glDeleteBuffers(static_cast<GLsizei>(buffers.size()), buffers.data());
    if (!textures.empty()) glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
  }

  GLuint stream(const void* data, std::size_t bytes) {
    if (next_buffer == buffers.size()) {
      GLuint b = 0;
      glGenBuffers(1, &b);
      buffers.push_back(b);
    }
    const GLuint b = buffers[next_buffer++];
    glBindBuffer(GL_ARRAY_BUFFER, b);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STREAM_DRAW);
    return b;
  }
  template <class T>
  GLuint stream(const std::vector<T>& v) {
    return stream(v.data(), v.size() * sizeof(T));
  }

  static void attrib(GLuint location, GLuint buffer, int components, std::size_t stride, std::size_t offset,
                     GLuint divisor) {
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glEnableVertexAttribArray(location);
    glVertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride),
                          reinterpret_cast<const void*>(offset));
    glVertexAttribDivisor(location, divisor);
  }
  static void reset_attribs() {
    for (GLuint i = 0; i < 8; ++i) {
      glDisableVertexAttribArray(i);
      glVertexAttribDivisor(i, 0);
    }
  }

  void use(const Program& p, const Eigen::Matrix4f& clip_from_world) const {
    glUseProgram(p.id);
    glUniformMatrix4fv(p.clip_from_world, 1, GL_FALSE, clip_from_world.data());  // column-major, as Eigen
    glUniform2f(p.viewport_size, viewport_size.x(), viewport_size.y());
  }

  void upload_images(const std::vector<cv::Mat>& images) {
    while (textures.size() < images.size()) {
      GLuint t = 0;
      glGenTextures(1, &t);
      textures.push_back(t);
    }
    image_sizes.assign(images.size(), Eigen::Vector2f::Zero());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (std::size_t i = 0; i < images.size(); ++i) {
      const cv::Mat& m = images[i];
      if (m.cols > max_texture_size || m.rows > max_texture_size)
        throw InputError("<gl>", "images[" + std::to_string(i) + "]",
                         "image " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                             " exceeds the GL texture limit " + std::to_string(max_texture_size));
      glBindTexture(GL_TEXTURE_2D, textures[i]);
      glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(m.step[0] / m.elemSize()));
      GLint internal = GL_RGB8;
      GLenum format = GL_RGB;
      if (m.channels() == 1) {
        internal = GL_R8;
        format = GL_RED;
      } else if (m.channels() == 4) {
        internal = GL_RGBA8;
        format = GL_RGBA;
      }
      // Row 0 of the Mat (the image's top) becomes texture row t = 0, matching v down.
      glTexImage2D(GL_TEXTURE_2D, 0, internal, m.cols, m.rows, 0, format, GL_UNSIGNED_BYTE, m.data);
      const std::array<GLint, 4> gray{GL_RED, GL_RED, GL_RED, GL_ONE};
      const std::array<GLint, 4> same{GL_RED, GL_GREEN, GL_BLUE, GL_ALPHA};
      glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, m.channels() == 1 ? gray.data() : same.data());
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
      image_sizes[i] = Eigen::Vector2f(static_cast<float>(m.cols), static_cast<float>(m.rows));
    }
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  }

  void bind_image(int index, bool smooth) const {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, textures[static_cast<std::size_t>(index)]);
    const GLint filter = smooth ? GL_LINEAR : GL_NEAREST;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  }

  void draw_textured(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector2f>& texels,
                     int image, bool smooth, float opacity, const Eigen::Matrix4f& clip) {
    if (vertices.empty()) return;
    reset_attribs();
    use(textured, clip);
    bind_image(image, smooth);
    glUniform1i(textured.image, 0);
    const Eigen::Vector2f& size = image_sizes[static_cast<std::size_t>(image)];
    glUniform2f(textured.image_size, size.x(), size.y());
    glUniform1f(textured.opacity, opacity);
    attrib(0, stream(vertices), 3, 0, 0, 0);
    attrib(1, stream(texels), 2, 0, 0, 0);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size()));
  }

  template <class Point>
  void draw_lines(const LineSegments<Point>& lines, const Eigen::Matrix4f& clip) {
    if (lines.empty()) return;
    reset_attribs();
    use(line, clip);
    constexpr int dims = Point::RowsAtCompileTime;  // 2-D points get z = 0 from GL
    const GLuint ends = stream(lines.endpoints);
    attrib(0, ends, dims, 2 * sizeof(Point), 0, 1);
    attrib(1, ends, dims, 2 * sizeof(Point), sizeof(Point), 1);
    attrib(2, stream(lines.colors), 4, 0, 0, 1);
    attrib(3, stream(lines.widths), 1, 0, 0, 1);
    glDrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(lines.size()));
  }

  template <class Point>
  void draw_points(const PointSet<Point>& points, const Eigen::Matrix4f& clip) {
    if (points.empty()) return;
    reset_attribs();
    use(point, clip);
    glUniform1f(point.size, points.pixel_size);
    attrib(0, stream(points.positions), Point::RowsAtCompileTime, 0, 0, 0);
    attrib(1, stream(points.colors), 4, 0, 0, 0);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(points.size()));
  }

  // Instances of `corners` consecutive vec3 each; one color per instance.
  void draw_polygons(const Program& p, const std::vector<Eigen::Vector3f>& points, const std::vector<Rgba>& colors,
                     int corners, int vertices_per_instance, const Eigen::Matrix4f& clip) {
    if (colors.empty()) return;
    reset_attribs();
    use(p, clip);
    const GLuint b = stream(points);
    const std::size_t stride = corners * sizeof(Eigen::Vector3f);
    for (int k = 0; k < corners; ++k) attrib(k, b, 3, stride, k * sizeof(Eigen::Vector3f), 1);
    attrib(4, stream(colors), 4, 0, 0, 1);
    glDrawArraysInstanced(GL_TRIANGLES, 0, vertices_per_instance, static_cast<GLsizei>(colors.size()));
  }

  // Binds (to the bound VAO) an element buffer holding `pattern` for at least `quads`
  // quads, corner indices offset by 4 a quad.
  static void bind_indices(GLuint buffer, std::size_t& capacity, std::size_t quads,
                           const std::vector<GLuint>& pattern) {
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffer);
    if (quads <= capacity) return;
    const std::size_t grown = std::max(quads, 2 * capacity);
    std::vector<GLuint> indices;
    indices.reserve(grown * pattern.size());
    for (std::size_t q = 0; q < grown; ++q)
      for (GLuint k : pattern) indices.push_back(static_cast<GLuint>(4 * q) + k);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(GLuint)), indices.data(),
                 GL_STATIC_DRAW);
    capacity = grown;
  }

  // False when the batch is too large for the indexed path (32-bit indices, buffer
  // texture size); the caller then uses the instanced one.
  bool draw_indexed_quads(const Quads& q, bool outline, const Eigen::Matrix4f& clip) {
    const std::size_t n = q.size();
    if (4 * n >= std::numeric_limits<GLuint>::max() / 2 || n > static_cast<std::size_t>(max_texture_buffer))
      return false;
    reset_attribs();
    use(indexed_quad, clip);
    attrib(0, stream(q.corners), 3, 0, 0, 0);
    const GLuint colors = stream(q.colors);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_BUFFER, color_texture);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, colors);
    glUniform1i(indexed_quad.colors, 1);
    if (outline) {
      bind_indices(line_indices, line_index_quads, n, {0, 1, 1, 2, 2, 3, 3, 0});
      glLineWidth(1.0f);
      glDrawElements(GL_LINES, static_cast<GLsizei>(8 * n), GL_UNSIGNED_INT, nullptr);
    } else {
      bind_indices(triangle_indices, triangle_index_quads, n, {0, 1, 2, 0, 2, 3});
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(6 * n), GL_UNSIGNED_INT, nullptr);
    }
    glActiveTexture(GL_TEXTURE0);
    return true;
  }

  void draw(const Display& d, const Viewport& area) {
    validate(d);
    next_buffer = 0;
    glBindVertexArray(vao);
    glEnable(GL_SCISSOR_TEST);
    glScissor(area.x, area.y, area.width, area.height);
    glClearColor(d.clear_color.r, d.clear_color.g, d.clear_color.b, d.clear_color.a);
    glClearDepth(1.0);
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);

    const Viewport vp = fit_viewport(d.width, d.height, area);
    glViewport(vp.x, vp.y, vp.width, vp.height);
    viewport_size = Eigen::Vector2f(static_cast<float>(vp.width), static_cast<float>(vp.height));
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    upload_images(d.images);

    const Eigen::Matrix4f image_clip = clip_from_image(d.width, d.height).cast<float>();
    glDisable(GL_DEPTH_TEST);
    if (d.overlay.background_image >= 0) {
      const Eigen::Vector2f& size = image_sizes[static_cast<std::size_t>(d.overlay.background_image)];
      const float w = static_cast<float>(d.width) - 0.5f, h = static_cast<float>(d.height) - 0.5f;
      const float iw = size.x() - 0.5f, ih = size.y() - 0.5f;
      const std::vector<Eigen::Vector3f> corners{{-0.5f, -0.5f, 0}, {w, -0.5f, 0}, {w, h, 0},
                                                 {-0.5f, -0.5f, 0}, {w, h, 0},     {-0.5f, h, 0}};
      const std::vector<Eigen::Vector2f> texels{{-0.5f, -0.5f}, {iw, -0.5f}, {iw, ih},
                                                {-0.5f, -0.5f}, {iw, ih},    {-0.5f, ih}};
      draw_textured(corners, texels, d.overlay.background_image, false, 1.0f, image_clip);
    }

    const Layer3D& s = d.scene;
    if (!s.empty()) {
      const Eigen::Matrix4f clip = clip_from_world(d.camera, vp.width, vp.height).cast<float>();
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LEQUAL);
      // Surfaces step back a little so model edges lying on them win the depth test.
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1.0f, 1.0f);
      draw_polygons(triangle, s.triangles.vertices, s.triangles.colors, 3, 3, clip);
      for (const auto& t : s.textured) draw_textured(t.vertices, t.texels, t.image, t.smooth, t.opacity, clip);
      for (const auto& q : s.quads)
        if (q.style == QuadStyle::filled && !q.empty() && !draw_indexed_quads(q, false, clip))
          draw_polygons(quad, q.corners, q.colors, 4, 6, clip);
      glDisable(GL_POLYGON_OFFSET_FILL);
      draw_lines(s.lines, clip);
      for (const auto& q : s.quads)
        if (q.style == QuadStyle::outline && !q.empty() &&
            !(q.outline_width == 1.0f && draw_indexed_quads(q, true, clip))) {
          // draw_polygons sets up the corner attributes; the outline program reads the
          // same layout and its own width.
          glUseProgram(outline.id);
          glUniform1f(outline.width, q.outline_width);
          draw_polygons(outline, q.corners, q.colors, 4, 24, clip);
        }
      draw_points(s.points, clip);
      glDisable(GL_DEPTH_TEST);
    }

    draw_lines(d.overlay.lines, image_clip);
    draw_points(d.overlay.points, image_clip);

    reset_attribs();
    glDisable(GL_BLEND);
    glUseProgram(0);
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;
void Renderer::draw(const Display& display, const Viewport& area) { impl_->draw(display, area); }

// ---------------------------------------------------------------- headless

namespace {

// Framebuffer with color + depth renderbuffers; multisampled when samples > 1.
struct Framebuffer {
  GLuint fbo = 0, color = 0, depth = 0;

  Framebuffer(int width, int height, int samples, bool with_depth) {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &color);
    glBindRenderbuffer(GL_RENDERBUFFER, color);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    if (with_depth) {
      glGenRenderbuffers(1, &depth);
      glBindRenderbuffer(GL_RENDERBUFFER, depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24, width,
                                       height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    }
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      release();
      fail("offscreen framebuffer " + std::to_string(width) + "x" + std::to_string(height) + " incomplete (status " +
           std::to_string(status) + ")");
    }
  }
  ~Framebuffer() { release(); }
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  void release() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (depth) glDeleteRenderbuffers(1, &depth);
    if (color) glDeleteRenderbuffers(1, &color);
    if (fbo) glDeleteFramebuffers(1, &fbo);
    fbo = color = depth = 0;
  }
};

}  // namespace

struct HeadlessRenderer::Impl {
  // Declared in construction order; destroyed in reverse, so GL objects go while the
  // context still exists.
  HeadlessContext context;
  Renderer renderer;
  int samples = 1;
  int width = 0, height = 0;
  GLint max_size = 0;
  std::unique_ptr<Framebuffer> draw_target;     // multisampled or not
  std::unique_ptr<Framebuffer> resolve_target;  // only when samples > 1

  explicit Impl(int requested_samples) {
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    samples = std::clamp(requested_samples, 1, std::max(1, static_cast<int>(max_samples)));
  }
  ~Impl() {
    context.make_current();
    resolve_target.reset();
    draw_target.reset();
  }

  void draw(const Display& display, int w, int h) {
    if (w <= 0 || h <= 0 || w > max_size || h > max_size)
      fail("output size " + std::to_string(w) + "x" + std::to_string(h) + " outside 1.." + std::to_string(max_size));
    context.make_current();
    if (w != width || h != height || !draw_target) {
      resolve_target.reset();
      draw_target.reset();
      draw_target = std::make_unique<Framebuffer>(w, h, samples, true);
      if (samples > 1) resolve_target = std::make_unique<Framebuffer>(w, h, 1, false);
      width = w;
      height = h;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, draw_target->fbo);
    renderer.draw(display, {0, 0, w, h});
    if (resolve_target) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, draw_target->fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_target->fbo);
      glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
  }

  cv::Mat read() const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_target ? resolve_target->fbo : draw_target->fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    cv::Mat bottom_up(height, width, CV_8UC3);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) fail("OpenGL error " + std::to_string(err) + " while rendering");
    cv::Mat top_down;
    cv::flip(bottom_up, top_down, 0);  // GL rows start at the bottom, images at the top
    return top_down;
  }
};

HeadlessRenderer::HeadlessRenderer(int samples) : impl_(std::make_unique<Impl>(samples)) {}
HeadlessRenderer::~HeadlessRenderer() = default;

cv::Mat HeadlessRenderer::render(const Display& display, int width, int height) {
  impl_->draw(display, width, height);
  return impl_->read();
}

void HeadlessRenderer::draw_only(const Display& display, int width, int height) {
  impl_->draw(display, width, height);
  glFinish();
}

const std::string& HeadlessRenderer::description() const { return impl_->context.description(); }
int HeadlessRenderer::samples() const { return impl_->samples; }

cv::Mat render_to_image(const Display& display, int width, int height, int samples) {
  HeadlessRenderer r(samples);
  return r.render(display, width, height);
}

}  // namespace mv
