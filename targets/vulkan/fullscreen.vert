#version 450 core
// The full-screen triangle every fragment pass of the vulkan target is drawn with: three
// vertices from gl_VertexIndex, no vertex buffer. Vulkan's clip-space y points down, so the
// triangle's first row of pixels (framebuffer y 0, gl_FragCoord.y 0.5) is the image's
// first row in memory, as in GL: no flip anywhere (interface.py, "Row order").
void main() {
    vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
