#version 450
// The head's mesh: positions in metres in the head's frame, taken to clip
// space by `clip` (lens, eye and the head's turn); normals turned by the
// head's rotation (`turn`'s upper 3x3) for the lighting; the face image's
// coordinates passed on. `turn[3].w` is 1 to shade, 0 to show the face
// image as it is (an emissive kiosk).

layout(push_constant) uniform Push {
    mat4 clip;
    mat4 turn;
} push;

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) out float v_shade;

void main() {
    gl_Position = push.clip * vec4(position, 1.0);
    v_normal = mat3(push.turn) * normal;
    v_uv = uv;
    v_shade = push.turn[3].w;
}
