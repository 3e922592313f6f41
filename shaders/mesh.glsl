// The user's character (app/render/character.py, app/render/figure_renderer.py): the vertices
// shaders/skin.glsl skinned into world space, drawn as the figure's planar shadow
// (shadow_pass = 1: flattened onto the floor along the light and put on the far plane, as
// shaders/box.glsl does) and as the mesh, shaded like the boxes (hemisphere ambient, a key
// and a fill light) in the material's base colour times its texture.
#version 330

#if defined VERTEX_SHADER

in vec3 in_world;
in vec3 in_world_normal;
in vec2 in_uv;

uniform mat4 view_projection;
uniform mat4 shadow_matrix;
uniform int shadow_pass;

out vec3 v_normal;
out vec2 v_uv;

void main() {
    v_uv = in_uv;
    v_normal = in_world_normal;
    vec4 world = vec4(in_world, 1.0);
    if (shadow_pass == 1) {
        vec4 clip = view_projection * (shadow_matrix * world);
        clip.z = clip.w;  // depth 1: on the far plane
        gl_Position = clip;
        return;
    }
    gl_Position = view_projection * world;
}

#elif defined FRAGMENT_SHADER

in vec3 v_normal;
in vec2 v_uv;

uniform sampler2D base_texture;  // a white texel where the material has no texture
uniform vec4 base_color;
uniform int shadow_pass;
uniform vec3 light_direction;   // towards the light, unit length
uniform vec3 fill_direction;    // a weaker second light, unit length
uniform vec4 shadow_color;
uniform vec4 tint;              // rgb mixed into the colour by tint.a (ghost, onion skin)
uniform float alpha;

out vec4 frag_color;

void main() {
    if (shadow_pass == 1) {
        frag_color = shadow_color;
        return;
    }
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) {
        n = -n;  // the inside of a double-sided surface
    }
    float hemi = 0.5 + 0.5 * n.y;
    vec3 ambient = mix(vec3(0.50, 0.48, 0.46), vec3(0.66, 0.68, 0.72), hemi);
    float key = max(dot(n, light_direction), 0.0);
    float fill = max(dot(n, fill_direction), 0.0);
    vec3 color = base_color.rgb * texture(base_texture, v_uv).rgb;
    vec3 base = mix(color, tint.rgb, tint.a);
    vec3 lit = base * (ambient + 0.55 * key + 0.18 * fill);
    frag_color = vec4(min(lit, vec3(1.0)), alpha);
}

#endif
