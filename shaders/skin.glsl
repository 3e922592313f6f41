// Linear blend skinning by transform feedback (app/render/figure_renderer.py): each vertex of
// the character blends up to four joint matrices, read from a float texture (row joint_row
// holds one figure's matrices, four texels, the columns, a joint), and its world position and
// normal are captured into a buffer that shaders/mesh.glsl then draws, shadow and mesh alike.
// Skinning once per figure and frame, rather than in every pass and for every index: on a CPU
// rasteriser the vertex stage runs on one thread and costs more than the pixels.
#version 330

#if defined VERTEX_SHADER

in vec3 in_position;
in vec3 in_normal;
in vec4 in_joints;
in vec4 in_weights;

uniform sampler2D joint_matrices;
uniform int joint_row;

out vec3 out_position;
out vec3 out_normal;

mat4 joint_matrix(float joint) {
    int x = int(joint + 0.5) * 4;
    return mat4(texelFetch(joint_matrices, ivec2(x, joint_row), 0),
                texelFetch(joint_matrices, ivec2(x + 1, joint_row), 0),
                texelFetch(joint_matrices, ivec2(x + 2, joint_row), 0),
                texelFetch(joint_matrices, ivec2(x + 3, joint_row), 0));
}

void main() {
    mat4 skin = in_weights.x * joint_matrix(in_joints.x) + in_weights.y * joint_matrix(in_joints.y)
              + in_weights.z * joint_matrix(in_joints.z) + in_weights.w * joint_matrix(in_joints.w);
    out_position = (skin * vec4(in_position, 1.0)).xyz;
    // Normals by the cofactor matrix (the inverse transpose up to scale): right under the
    // non-uniform scale of a volume-preserving bone.
    mat3 m = mat3(skin);
    out_normal = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])) * in_normal;
    gl_Position = vec4(out_position, 1.0);
}

#elif defined FRAGMENT_SHADER

// Not linked: the program only captures its vertex outputs.
out vec4 frag_color;

void main() {
    frag_color = vec4(1.0);
}

#endif
