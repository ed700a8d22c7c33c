#pragma once
// Elevation sources (PAPER.md section 4; issue 5 "Elevation"). Pure CPU.
//
// A GeoGrid is an equirectangular grid of heights in metres, wrapped in longitude,
// with its registration folded into two numbers: the (lat, lon) of sample (0, 0) and
// the signed steps between samples. Sampling is bicubic (Catmull-Rom) between rows;
// between the outermost row and a pole it blends linearly into one pole value (the
// mean of that row), so a pole is single-valued and no row is smeared around it.
//
// HeightField is the one continuous height function the quadtree, the culling and the
// glTF export all sample: base (DEM or procedural) plus deterministic fBm detail whose
// octave o is gradient noise on the lattice of quadtree level o. Gradient noise is zero
// on its own lattice, so a quadtree vertex born at level k sees only octaves <= k, and
// every vertex height is a pure function of its position (no cracks, no pops).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace orrery {
class DataPath;
}

namespace orrery::terrain {

enum class Registration { node, cell };
const char* to_string(Registration r);
Registration registration_from_string(const std::string& s);  // throws orrery::Error

struct GeoGrid {
  int width = 0, height = 0;
  double lon_first_deg = -180.0;  // longitude of column 0's sample
  double lat_first_deg = 90.0;    // latitude of row 0's sample
  double dlon_deg = 1.0;          // step between columns (> 0, eastwards)
  double dlat_deg = -1.0;         // step between rows (< 0: north at the top)
  std::vector<float> values_m;    // row-major, row 0 first
  float min_m = 0, max_m = 0;
  double pole_first_m = 0, pole_last_m = 0;  // means of the first and last rows
  double inv_dlon = 1.0, inv_dlat = -1.0;    // 1 / the steps (set by finish())

  float at(int i, int j) const { return values_m[static_cast<std::size_t>(j) * width + i]; }
  // Bicubic sample at (lat, lon) in degrees; any lon, lat in [-90, 90].
  double sample(double lat_deg, double lon_deg) const;
  // Same, with the derivatives per column and per row (metres per sample step).
  double sample(double lat_deg, double lon_deg, double& d_col, double& d_row) const;
  double spacing_deg() const { return dlon_deg; }
  // Call after filling values_m: filters the polar rows along themselves to the row
  // spacing (isotropic resolution; see isotropic_rows), computes min/max and pole values.
  void finish();
  void isotropic_rows();
};

// Loaders. Every failure throws orrery::Error naming the file, what is wrong and the
// valid range; nothing is written.
// 16-bit grayscale PNG, equirectangular, column 0 at -180 deg, north at the top.
// metres = value * scale + offset. Node: sample (i, j) at (90 - j*180/H, -180 + i*360/W)
// (or 180/(H-1) when H = W/2 + 1, i.e. both poles stored); cell: half a pixel inside.
GeoGrid load_png_dem(const std::filesystem::path& path, double scale = 1.0,
                     double offset = -32768.0, Registration reg = Registration::cell);
// PDS MEGDR image: raw big-endian int16 metres, W = 2 H, cell-registered, column 0
// starting at 0 deg E (not -180), north at the top. An attached PDS label is skipped.
GeoGrid load_pds_img(const std::filesystem::path& path, double scale = 1.0, double offset = 0.0);
// ETOPO5 netCDF (Ferret's etopo5.cdf: variable ROSE over ETOPO05_Y x ETOPO05_X), node
// registered, read with libnetcdf.
GeoGrid load_etopo5_netcdf(const std::filesystem::path& path);
// Picks the loader by extension (.png, .img, .cdf/.nc).
GeoGrid load_dem(const std::filesystem::path& path, double scale, double offset, Registration reg);

// Procedural detail and procedural planets.
struct DetailSettings {
  bool enabled = true;
  // Octave amplitude = roughness * its wavelength (a self-similar slope of ~roughness
  // per octave); octaves start where the lattice is finer than the data.
  double roughness = 0.015;
  std::uint32_t seed = 1;
};

// Lattice the detail noise lives on: tiles_x x tiles_y tiles, level o has 2^o cells per
// tile side. Must match the quadtree's tile layout.
struct Lattice {
  int tiles_x = 24, tiles_y = 12;
};

class HeightField {
 public:
  // grid may be null: then the base is a procedural planet (fBm continents).
  HeightField(std::shared_ptr<const GeoGrid> grid, double radius_m, bool ocean_at_sea_level,
              DetailSettings detail, Lattice lattice, std::string source_description);

  double radius_m() const { return radius_m_; }
  bool ocean() const { return ocean_; }
  const Lattice& lattice() const { return lattice_; }
  const std::string& source() const { return source_; }
  const GeoGrid* grid() const { return grid_.get(); }
  int first_detail_octave() const { return first_octave_; }
  double detail_roughness() const { return detail_.enabled ? detail_.roughness : 0.0; }
  double octave_amplitude_m(int octave) const;  // 0 below the first detail octave
  // Detail fades poleward of 60 degrees with the lattice cells' width (cos lat), so the
  // noise's slope stays bounded where the lat/lon cells pinch together at a pole.
  static double detail_scale(double lat_deg);
  // Upper bound of |sum of detail octaves >= octave| (for bounding boxes).
  double detail_bound_m(int octave) const;
  // Detail follows the data's ruggedness: amplitude x clamp(slope / 0.03, 0.1, 1), so
  // plains stay flat and mountains get rough; from kRuggedRidged up it turns ridged (sharp
  // crests), fully at kRuggedMax. Slope = |grad| of the interpolated DEM. (Issue 14: smooth
  // detail read as rolling hills from 3 km; more amplitude cost triangles as its square.)
  static constexpr double kRuggedMin = 0.1, kRuggedMax = 1.0, kRuggedSlope = 0.03, kRuggedRidged = 0.4;
  double ruggedness(double lat_deg, double lon_deg) const;
  // Lattice level whose cell (node) size is about wavelength_m at the equator.
  double node_size_m(int level) const;

  double base_m(double lat_deg, double lon_deg) const;
  // Height at an arbitrary point with octaves up to max_octave (the export uses the
  // octave matching its spacing). Raw: bathymetry included.
  double height_m(double lat_deg, double lon_deg, int max_octave) const;
  // Height at a quadtree lattice point: gi in [0, tiles_x * 2^levels], gj in
  // [0, tiles_y * 2^levels] counted from the north pole. Octaves finer than the
  // point's birth level vanish there exactly, so they are skipped.
  double height_at_lattice(std::int64_t gi, std::int64_t gj, int levels) const;
  // What is drawn: the ocean at sea level for Earth.
  double display_m(double raw_m) const { return ocean_ && raw_m < 0.0 ? 0.0 : raw_m; }
  float min_m() const { return min_m_; }
  float max_m() const { return max_m_; }

  // Octave o of gradient noise in [-1, 1] at lattice coordinates (u, v) in cells.
  double noise(int octave, double u, double v) const;
  // The detail octaves' sum (and, ridged, the same octaves as -|noise|), four octaves at once
  // where the CPU allows (AVX2) or one at a time: the same bits either way (tested).
  double detail_m_by(double u0, double v0, int from_octave, int to_octave, double& ridged, bool four_at_once) const;

 private:
  // The detail octaves' sum, and (ridged) the same octaves as -|noise|.
  double detail_m(double u0, double v0, int from_octave, int to_octave, double& ridged) const;
  double ruggedness_from(double lat_deg, double d_col, double d_row) const;
  double base_and_detail(double lat_deg, double lon_deg, double detail, double ridged) const;

  std::shared_ptr<const GeoGrid> grid_;
  double radius_m_;
  bool ocean_;
  DetailSettings detail_;
  Lattice lattice_;
  std::string source_;
  int first_octave_ = 0;
  static constexpr int kAmplitudeTable = 48;
  double amplitude_[kAmplitudeTable] = {};  // roughness * node_size_m(o), no ldexp per sample
  double inv_col_m_ = 0, inv_row_m_ = 0;      // 1 / metres between the grid's columns (at the
                                              // equator) and rows
  float min_m_ = 0, max_m_ = 0;
};

}  // namespace orrery::terrain
