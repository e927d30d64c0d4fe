#version 450
// The face image on the head, lit by a key light from the upper left in
// front and a dimmer fill from the right, over an ambient part (in the
// head's frame: +X the viewer's right, +Y up, +Z toward the viewer).

layout(set = 0, binding = 0) uniform texture2D face;
layout(set = 0, binding = 1) uniform sampler face_sampler;

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 2) in float v_shade;

layout(location = 0) out vec4 out_color;

void main() {
    vec4 color = texture(sampler2D(face, face_sampler), v_uv);
    vec3 n = normalize(v_normal);
    float key = max(dot(n, normalize(vec3(-0.5, 0.6, 0.8))), 0.0);
    float fill = max(dot(n, normalize(vec3(0.7, 0.1, 0.6))), 0.0);
    float light = 0.35 + 0.55 * key + 0.25 * fill;
    float lit = mix(1.0, min(light, 1.1), v_shade);
    out_color = vec4(min(color.rgb * lit, vec3(1.0)), 1.0);
}
