// The floor grid: lines on the plane y = floor, fading out with the distance from
// the grid's centre so the floor ends softly instead of at a hard edge. The same
// draw call ends with the panel's one-pixel frame: vertices with in_frame = 1 are
// already in normalised device coordinates and take frame_color.
#version 330

#if defined VERTEX_SHADER

in vec2 in_position;            // (x, z) relative to the grid centre; NDC for the frame
in float in_frame;              // 1: a vertex of the panel frame

uniform mat4 view_projection;
uniform vec3 center;            // world position of the grid centre (y = floor)

out vec2 v_offset;
flat out int v_frame;

void main() {
    v_offset = in_position;
    v_frame = in_frame > 0.5 ? 1 : 0;
    if (v_frame == 1) {
        gl_Position = vec4(in_position, 0.0, 1.0);
        return;
    }
    gl_Position = view_projection * vec4(center.x + in_position.x, center.y, center.z + in_position.y, 1.0);
}

#elif defined FRAGMENT_SHADER

in vec2 v_offset;
flat in int v_frame;

uniform vec4 line_color;
uniform vec4 frame_color;
uniform float radius;           // distance at which the lines have faded out

out vec4 frag_color;

void main() {
    if (v_frame == 1) {
        frag_color = frame_color;
        return;
    }
    float fade = 1.0 - smoothstep(0.35 * radius, radius, length(v_offset));
    frag_color = vec4(line_color.rgb, line_color.a * fade);
}

#endif
