// The user's character (app/render/character.py, app/render/figure_renderer.py): linear blend
// skinning in the vertex stage, each vertex blending up to four joint matrices read from a
// float texture (row joint_row holds one figure's matrices: three texels a joint, the first three
// rows of its affine matrix, whose last row is 0 0 0 1; a CPU rasteriser pays for every fetch, so
// the constant row is not fetched),
// shaded like the boxes (hemisphere ambient, a key and a fill light) in the material's base
// colour times its texture. Skinning here rather than in a transform-feedback pass first: on a
// CPU rasteriser the vertex stage is compiled to vector code, while capturing its outputs is a
// per-vertex copy and a second pass over the vertices.
//
// One file, three programs (app/render/shaders.py inserts the defines after #version):
// - no define: the mesh in its base colour (a material without a texture);
// - TEXTURED: the mesh in its base colour times its texture;
// - SHADOW: the figure's planar shadow (flattened onto the floor along the light and put on
//   the far plane, as shaders/box.glsl does), one flat colour, no normals.
// Separate programs rather than a uniform switch: a CPU rasteriser runs both sides of a branch
// for every fragment block, so a shadow pass behind a uniform test paid for the texture and
// the lighting of every shadow pixel, and an untextured material for a texture lookup.
#version 330

#if defined VERTEX_SHADER

in vec3 in_position;
in vec4 in_joints;
in vec4 in_weights;
#if !defined SHADOW
in vec3 in_normal;
#endif
#if defined TEXTURED
in vec2 in_uv;
out vec2 v_uv;
#endif

uniform sampler2D joint_matrices;
uniform int joint_row;
uniform mat4 view_projection;
#if defined SHADOW
uniform mat4 shadow_matrix;
#else
out vec3 v_normal;
#endif

// Adds weight times the rows of joint's matrix to the blended rows r0, r1, r2.
void add_joint(float joint, float weight, inout vec4 r0, inout vec4 r1, inout vec4 r2) {
    int x = int(joint + 0.5) * 3;
    r0 += weight * texelFetch(joint_matrices, ivec2(x, joint_row), 0);
    r1 += weight * texelFetch(joint_matrices, ivec2(x + 1, joint_row), 0);
    r2 += weight * texelFetch(joint_matrices, ivec2(x + 2, joint_row), 0);
}

void main() {
    vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
    add_joint(in_joints.x, in_weights.x, r0, r1, r2);
    add_joint(in_joints.y, in_weights.y, r0, r1, r2);
    add_joint(in_joints.z, in_weights.z, r0, r1, r2);
    add_joint(in_joints.w, in_weights.w, r0, r1, r2);
    vec4 p = vec4(in_position, 1.0);
    // w: the sum of the weights (the blended last row), as the blend of whole matrices gives.
    vec4 world = vec4(dot(r0, p), dot(r1, p), dot(r2, p), dot(in_weights, vec4(1.0)));
#if defined SHADOW
    vec4 clip = view_projection * (shadow_matrix * world);
    clip.z = clip.w;  // depth 1: on the far plane
    gl_Position = clip;
#else
#if defined TEXTURED
    v_uv = in_uv;
#endif
    // Normals by the cofactor matrix (the inverse transpose up to scale): right under the
    // non-uniform scale of a volume-preserving bone.
    mat3 m = transpose(mat3(r0.xyz, r1.xyz, r2.xyz));
    v_normal = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])) * in_normal;
    gl_Position = view_projection * world;
#endif
}

#elif defined FRAGMENT_SHADER

out vec4 frag_color;

#if defined SHADOW

uniform vec4 shadow_color;

void main() {
    frag_color = shadow_color;
}

#else

in vec3 v_normal;
#if defined TEXTURED
in vec2 v_uv;
uniform sampler2D base_texture;
#endif
uniform vec4 base_color;
uniform vec3 light_direction;   // towards the light, unit length
uniform vec3 fill_direction;    // a weaker second light, unit length
uniform vec4 tint;              // rgb mixed into the colour by tint.a (ghost, onion skin)
uniform float alpha;

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) {
        n = -n;  // the inside of a double-sided surface
    }
    float hemi = 0.5 + 0.5 * n.y;
    vec3 ambient = mix(vec3(0.50, 0.48, 0.46), vec3(0.66, 0.68, 0.72), hemi);
    float key = max(dot(n, light_direction), 0.0);
    float fill = max(dot(n, fill_direction), 0.0);
#if defined TEXTURED
    vec3 color = base_color.rgb * texture(base_texture, v_uv).rgb;
#else
    vec3 color = base_color.rgb;
#endif
    vec3 base = mix(color, tint.rgb, tint.a);
    vec3 lit = base * (ambient + 0.55 * key + 0.18 * fill);
    frag_color = vec4(min(lit, vec3(1.0)), alpha);
}

#endif

#endif
