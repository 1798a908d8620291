#version 330 core

// adsl: a translucent part casts a partial shadow. The shadow pass leaves out
// the fraction shadow_gap of its texels (in quarters) in an ordered 2 x 2
// pattern, which the shadow lookup's four half-texel taps (mesh.frag, PCF)
// average into an even, lighter shadow. Opaque
// parts and every other depth pass keep 0 (all texels).
uniform float shadow_gap;

out vec4 frag_color;

void main()
{
    if (shadow_gap > 0.0) {
        const float bayer[4] = float[4](0.0, 2.0, 3.0, 1.0);
        ivec2 p = ivec2(gl_FragCoord.xy) & 1;
        if ((bayer[p.y * 2 + p.x] + 0.5) / 4.0 < shadow_gap) discard;
    }
    frag_color = vec4(1.0);
}
