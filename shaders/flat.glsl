// Flat-coloured 2D lines in normalised device coordinates (the panel frame).
#version 330

#if defined VERTEX_SHADER

in vec2 in_position;

void main() {
    gl_Position = vec4(in_position, 0.0, 1.0);
}

#elif defined FRAGMENT_SHADER

uniform vec4 color;

out vec4 frag_color;

void main() {
    frag_color = color;
}

#endif
