// The floor grid: lines on the plane y = floor, fading out with the distance from
// the grid's centre so the floor ends softly instead of at a hard edge.
#version 330

#if defined VERTEX_SHADER

in vec2 in_position;            // (x, z) relative to the grid centre

uniform mat4 view_projection;
uniform vec3 center;            // world position of the grid centre (y = floor)

out vec2 v_offset;

void main() {
    v_offset = in_position;
    gl_Position = view_projection * vec4(center.x + in_position.x, center.y, center.z + in_position.y, 1.0);
}

#elif defined FRAGMENT_SHADER

in vec2 v_offset;

uniform vec4 line_color;
uniform float radius;           // distance at which the lines have faded out

out vec4 frag_color;

void main() {
    float fade = 1.0 - smoothstep(0.35 * radius, radius, length(v_offset));
    frag_color = vec4(line_color.rgb, line_color.a * fade);
}

#endif
