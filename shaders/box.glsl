// Shaded boxes, one instance per skeleton object (app/render/figure_renderer.py).
// A unit cube (x, z in [-0.5, 0.5], y in [0, 1]) is placed by a per-instance model
// matrix whose columns are the box's width, length and depth axes in world space
// (orthogonal, so mat3(model) maps face normals to the right directions).
// One draw call draws the figure's planar shadow and then its boxes: the instances
// below shadow_instances are the boxes flattened onto the floor along the light, put
// on the far plane (so the depth test never lets them cover a box, and a box never
// loses to them); shadows_shown = 0 collapses them to nothing (the ghost casts none).
#version 330

#if defined VERTEX_SHADER

in vec3 in_position;
in vec3 in_normal;
in mat4 in_model;
in vec3 in_color;

uniform mat4 view_projection;
uniform mat4 shadow_matrix;
uniform int shadow_instances;
uniform int shadows_shown;

out vec3 v_normal;
out vec3 v_color;
flat out int v_shadow;

void main() {
    vec4 world = in_model * vec4(in_position, 1.0);
    v_shadow = gl_InstanceID < shadow_instances ? 1 : 0;
    v_normal = normalize(mat3(in_model) * in_normal);
    v_color = in_color;
    if (v_shadow == 1) {
        if (shadows_shown == 0) {
            gl_Position = vec4(0.0, 0.0, 0.0, 1.0);  // every corner at one point: no fragments
            return;
        }
        vec4 clip = view_projection * (shadow_matrix * world);
        clip.z = clip.w;  // depth 1: on the far plane
        gl_Position = clip;
        return;
    }
    gl_Position = view_projection * world;
}

#elif defined FRAGMENT_SHADER

in vec3 v_normal;
in vec3 v_color;
flat in int v_shadow;

uniform vec3 light_direction;   // towards the light, unit length
uniform vec3 fill_direction;    // a weaker second light, unit length
uniform vec4 shadow_color;
uniform vec4 tint;              // rgb mixed into the colour by tint.a (ghost)
uniform float alpha;

out vec4 frag_color;

void main() {
    if (v_shadow == 1) {
        frag_color = shadow_color;
        return;
    }
    vec3 n = normalize(v_normal);
    // Hemisphere ambient (sky above, warm ground below), a key light and a fill light:
    // matte, textbook-like shading in which each face of a box reads differently.
    float hemi = 0.5 + 0.5 * n.y;
    vec3 ambient = mix(vec3(0.50, 0.48, 0.46), vec3(0.66, 0.68, 0.72), hemi);
    float key = max(dot(n, light_direction), 0.0);
    float fill = max(dot(n, fill_direction), 0.0);
    vec3 base = mix(v_color, tint.rgb, tint.a);
    vec3 lit = base * (ambient + 0.55 * key + 0.18 * fill);
    frag_color = vec4(min(lit, vec3(1.0)), alpha);
}

#endif
