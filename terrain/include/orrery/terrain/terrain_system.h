#pragma once
// The ECS side of the terrain (issue 5). Put a TerrainComponent on the planet entity;
// register_systems() adds the "terrain" system, which re-runs LOD + culling only when
// the active camera (Transform, Camera), the planet's TerrainComponent, the scene
// settings or the service's viewport changed (run_if gives the reason otherwise).
//
// The renderer reads the result from the engine service:
//   auto& ts = engine.service<orrery::terrain::TerrainService>();
//   ts.set_viewport(width_px, height_px);          // before engine.update()
//   const TerrainMesh* mesh = ts.mesh();             // null until the system has run
//   if (mesh && mesh->revision != uploaded) { upload vertices/indices; ... }
//   // patches: see terrain_mesh.h (origin - camera in double, then float)
// Counters added to FrameStats: terrain.nodes_refined, terrain.tiles_culled,
// terrain.nodes_frustum_culled, terrain.patches, terrain.max_error_px_x1000; triangles.
#include <memory>
#include <string>

#include "orrery/core/engine.h"
#include "orrery/terrain/planet_terrain.h"
#include "orrery/terrain/terrain_lod.h"

namespace orrery::terrain {

struct TerrainComponent {
  TerrainSources sources;       // elevation and colour sources
  TileLayout layout;            // 24 x 12 tiles, per-tile 2^n + 1 grids
  LodSettings lod;              // lod.pixel_error < 0: use SceneSettings::terrain_pixel_error
  TerrainComponent() { lod.pixel_error = -1.0; }
  friend bool operator==(const TerrainComponent&, const TerrainComponent&) = default;
};

// Earth: 257^2 tiles; Mars: 65^2 (the paper's data sizes).
TerrainComponent terrain_preset(const std::string& planet);

class TerrainService {
 public:
  void set_viewport(int width_px, int height_px);
  int viewport_width() const { return width_; }
  int viewport_height() const { return height_; }
  const TerrainMesh* mesh() const { return has_mesh_ ? &mesh_ : nullptr; }
  const LodStats& stats() const { return stats_; }
  const std::string& elevation_source() const { return elevation_source_; }
  const std::string& albedo_source() const { return albedo_source_; }
  // The colour map for per-fragment sampling (null for a palette).
  const AlbedoSource* albedo() const { return terrain_.albedo.get(); }
  // Earth's city lights (emissive, linear RGB; same mapping as albedo()), else null.
  const AlbedoSource* night_lights() const { return terrain_.night_lights.get(); }
  TerrainLod* lod() { return lod_.get(); }
  Entity planet() const { return planet_; }

  // Used by the system.
  bool viewport_changed_since_run() const { return viewport_dirty_; }
  void run(Engine& engine, FrameStats& stats);

 private:
  int width_ = 1920, height_ = 1080;
  bool viewport_dirty_ = true;
  TerrainMesh mesh_;
  bool has_mesh_ = false;
  LodStats stats_;
  PlanetTerrain terrain_;
  std::unique_ptr<TerrainLod> lod_;
  TerrainComponent built_for_;
  Entity planet_ = null_entity;
  std::string elevation_source_, albedo_source_;
};

void register_systems(Engine& engine);

}  // namespace orrery::terrain
