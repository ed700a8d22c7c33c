#version 450 core
// Terrain leaves drawn from the terrain system's draw list (terrain/terrain_draw_list.h):
// one instance per leaf, gl_VertexID = the fan slot. The vertices the node adds are
// geomorphed here (terrain/morph.glsl) from the node's cached block and the instance's
// morph factors; nothing per vertex is uploaded per frame. Positions are relative to the
// node's origin, and the origin relative to the eye (double on the CPU), so the GPU never
// sees a planet-sized float.
#ifndef ATMOSPHERE_MODE
#define ATMOSPHERE_MODE 0
#endif
struct TerrainInstance {
  vec4 origin_rel;  // w: block slot
  vec4 corner[4];
  vec4 corner_normal[4];  // w: the corner's altitude fix (m; terrain_draw_list.h)
  vec4 centre_coarse;  // w: the centre's morph
  vec4 centre_coarse_normal;  // w: the centre's altitude fix (m)
  vec4 edge_morph;
};
layout(std430, binding = 0) readonly buffer TerrainInstances { TerrainInstance terrain_instances[]; };
#include "common/terrain_block.glsl"
#include "terrain/morph.glsl"
uniform int u_first_instance;  // the fan variant's first instance
uniform vec3 u_eye_offset;     // the draw list's eye - the camera (planet frame), ~0
uniform int u_ocean;           // 1: elevation < 0 is water at sea level
uniform vec3 u_ocean_albedo;
out vec3 v_position_rel;
out vec3 v_normal;
out vec3 v_albedo;
out float v_altitude;  // vertex altitude above the camera radius (common/surface.glsl)
out vec2 v_node_uv;    // position in the node (0..1, x east, y south): the normal map's
flat out int v_block;
#include "common/view.glsl"
#include "common/surface.glsl"
#if ATMOSPHERE_MODE == 3
#include "atmosphere/raymarch.glsl"
out vec3 v_inscatter;
out vec3 v_transmittance;
out vec3 v_sun_transmittance;
#endif
void main() {
  TerrainInstance ti = terrain_instances[u_first_instance + gl_InstanceID];
  int block = int(ti.origin_rel.w);
  int s = gl_VertexID;
  vec4 pe = terrain_block_vertex(block, s, 0);
  vec4 nu = terrain_block_vertex(block, s, 1);
  vec4 av = terrain_block_vertex(block, s, 2);
  vec3 pos;
  vec3 nrm;
  vec3 base = ti.origin_rel.xyz + u_eye_offset;
  // The altitude the atmosphere sees (terrain_draw_list.h, "the altitude fix"): the drawn
  // one plus what the morph's pull to a chord took; an edge midpoint's from its corners'.
  float altitude_fix = 0.0;
  bool edge_morphing = false;
  float edge_coarse_altitude = 0.0, edge_m = 1.0;
  if (s == kTerrainCentre) {
    altitude_fix = ti.centre_coarse_normal.w;
    pos = terrain_morph_position(ti.centre_coarse.xyz, pe.xyz, ti.centre_coarse.w);
    nrm = terrain_morph_normal(ti.centre_coarse_normal.xyz, nu.xyz, ti.centre_coarse.w);
  } else if (s < kTerrainFirstEdge) {
    pos = ti.corner[s - kTerrainFirstCorner].xyz;
    nrm = ti.corner_normal[s - kTerrainFirstCorner].xyz;
    altitude_fix = ti.corner_normal[s - kTerrainFirstCorner].w;
  } else {
    int d = s - kTerrainFirstEdge;
    int a = terrain_edge_corner_a(d), b = terrain_edge_corner_b(d);
    float m = ti.edge_morph[d];
    pos = terrain_morph_position(0.5 * (ti.corner[a].xyz + ti.corner[b].xyz), pe.xyz, m);
    nrm = terrain_morph_normal(0.5 * (ti.corner_normal[a].xyz + ti.corner_normal[b].xyz), nu.xyz, m);
    if (m < 1.0) {
      edge_morphing = true;
      edge_m = m;
      edge_coarse_altitude = 0.5 * (altitude_above_camera(u_camera_position, base + ti.corner[a].xyz) + ti.corner_normal[a].w +
                                    altitude_above_camera(u_camera_position, base + ti.corner[b].xyz) + ti.corner_normal[b].w);
    }
  }
  vec3 rel = base + pos;
  v_position_rel = rel;
  if (edge_morphing) {
    float fine_altitude = altitude_above_camera(u_camera_position, base + pe.xyz);
    v_altitude = edge_coarse_altitude + edge_m * (fine_altitude - edge_coarse_altitude);
  } else {
    v_altitude = altitude_above_camera(u_camera_position, rel) + altitude_fix;
  }
  v_normal = nrm;
  v_albedo = (u_ocean == 1 && pe.w < 0.0) ? u_ocean_albedo : av.xyz;
  v_node_uv = terrain_slot_uv(s);
  v_block = block;
#if ATMOSPHERE_MODE == 3
  float dist = length(rel);
  vec3 ground_p = u_camera_position + rel;
  vec3 tau_sun = rm_optical_depth_to_sun(ground_p + nrm * 1.0, u_sun_direction);
  v_sun_transmittance = tau_sun.x < 0.0 ? vec3(0.0) : exp(-tau_sun);
  v_inscatter = raymarch_radiance(u_camera_position, rel / max(dist, 1e-6), dist, u_sun_direction, v_transmittance);
#endif
  gl_Position = u_view_projection * vec4(rel, 1.0);
}
