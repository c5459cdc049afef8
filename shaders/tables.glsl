// @module tables
// @requires panel
// Vertex pulling. SwiftShader (the software renderer of headless Chromium) runs every instance of
// an instanced draw as a separate internal draw (~15 µs each), so the renderer draws plain
// indexed quads and triangles instead and every vertex finds its data in tables:
//   u_items:     one texel per drawn piece (a segment's quad, or a fill triangle):
//                instance << 12 | piece, the piece's index in the shape table;
//   u_instances: four texels per instance (body, ghost, tiled copy, or tile of the domain):
//                pose (α, β) | parity, scale, panel, width | rgba | fill shade, fill weight.
// One draw call still draws every entity of every panel (STYLE.md 19; issue: ≤ 8 per frame).

uniform highp sampler2D u_instances;
uniform highp usampler2D u_items;

// Table widths are powers of two (texel addresses by shifts and masks, not divisions).
const int INSTANCE_TEX_WIDTH = 1024; // texels; a multiple of 4, so an instance never straddles rows
const int INSTANCE_TEX_SHIFT = 10;
const int ITEM_TEX_WIDTH = 1024;
const int ITEM_TEX_SHIFT = 10;

// The item of piece `q`: (instance, the piece's segment or triangle in the shape table).
ivec2 fetchItem(int q) {
  uint e = texelFetch(u_items, ivec2(q & (ITEM_TEX_WIDTH - 1), q >> ITEM_TEX_SHIFT), 0).r;
  return ivec2(int(e >> 12u), int(e & 4095u));
}

// Texel j of instance i: 0 pose (α.re, α.im, β.re, β.im; normalised for the panel's κ),
// 1 (parity, scale = metric radius, panel, line width multiplier), 2 rgba, 3 (fill shade, fill
// weight, 0, 0).
vec4 instanceTexel(int i, int j) {
  int t = 4 * i + j;
  return texelFetch(u_instances, ivec2(t & (INSTANCE_TEX_WIDTH - 1), t >> INSTANCE_TEX_SHIFT), 0);
}
