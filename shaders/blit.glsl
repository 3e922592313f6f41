// Pixel-exact copy of a texture into a rectangle of the target framebuffer.
// Used to place a rendered panel (texelFetch: no filtering, so both halves of a
// row are copies of the same kind of image, bit for bit) and the frame label
// (premultiplied-free straight alpha, blended by the caller's blend state).
#version 330

#if defined VERTEX_SHADER

in vec2 in_position;            // unit square corners, 0..1

uniform vec4 rect_ndc;          // x0, y0, x1, y1 in normalised device coordinates

void main() {
    gl_Position = vec4(mix(rect_ndc.xy, rect_ndc.zw, in_position), 0.0, 1.0);
}

#elif defined FRAGMENT_SHADER

uniform sampler2D image;
uniform ivec2 origin;           // window pixel of the texture's lower-left texel
uniform int flip_y;             // 1: texture row 0 is the top of the image (Pillow)

out vec4 frag_color;

void main() {
    ivec2 size = textureSize(image, 0);
    ivec2 texel = ivec2(gl_FragCoord.xy) - origin;
    if (flip_y == 1) {
        texel.y = size.y - 1 - texel.y;
    }
    frag_color = texelFetch(image, clamp(texel, ivec2(0), size - 1), 0);
}

#endif
