#version 450 core
// shadergen's full-screen pass: one triangle from gl_VertexID (draw 3 vertices, no vertex
// buffer); it covers the viewport, so every pixel runs the fragment program once.
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
