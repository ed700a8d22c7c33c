#include "orrery/terrain/elevation.h"

#include <netcdf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#if !defined(ORRERY_NO_SIMD) && defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "orrery/core/error.h"
#include "orrery/core/file_util.h"
#include "orrery/core/image.h"

namespace orrery::terrain {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Catmull-Rom weights for fraction t.
inline void catmull_rom(double t, double w[4]) {
  double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}

inline int wrap(int i, int n) {
  if (i >= 0 && i < n) return i;  // the common case: no division
  i %= n;
  return i < 0 ? i + n : i;
}
// 2^k without a libm call (ldexp is one), exact for |k| < 1023.
inline double pow2(int k) { return std::bit_cast<double>(static_cast<std::uint64_t>(1023 + k) << 52); }
// floor() without a libm call (the baseline x86-64 target has no round instruction);
// exact for |x| < 2^62.
inline double fast_floor(double x) {
  double t = static_cast<double>(static_cast<std::int64_t>(x));
  return t > x ? t - 1.0 : t;
}

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

const char* to_string(Registration r) { return r == Registration::node ? "node" : "cell"; }

Registration registration_from_string(const std::string& s) {
  if (s == "node") return Registration::node;
  if (s == "cell") return Registration::cell;
  throw Error("DEM registration '" + s + "' is not one of: node, cell");
}

void GeoGrid::isotropic_rows() {
  // Poleward of 60 degrees a row's samples lie closer together (dlon cos(lat)) than the
  // rows do (dlat): a box filter along the row, as wide as the row spacing, leaves the
  // same resolution both ways. Without it the polar caps' square cells see column-to-
  // column noise that the rows cannot resolve. Means (and so the pole values) are kept.
  std::vector<double> prefix(static_cast<std::size_t>(width) + 1);
  std::vector<float> row(static_cast<std::size_t>(width));
  for (int j = 0; j < height; ++j) {
    double c = std::cos((lat_first_deg + j * dlat_deg) * kPi / 180.0);
    if (c >= 0.5) continue;
    double cols = std::abs(dlat_deg) / (dlon_deg * std::max(c, 1e-9));
    int half = static_cast<int>(std::min<double>(std::floor(0.5 * cols), (width - 1) / 2));
    if (half < 1) continue;
    float* r = &values_m[static_cast<std::size_t>(j) * width];
    prefix[0] = 0;
    for (int i = 0; i < width; ++i) prefix[i + 1] = prefix[i] + r[i];
    const double total = prefix[width];
    auto sum = [&](int a, int b) {  // r[a..b], indices wrapped, b - a < width
      int wa = wrap(a, width), wb = wrap(b, width);
      return wa <= wb ? prefix[wb + 1] - prefix[wa] : total - prefix[wa] + prefix[wb + 1];
    };
    for (int i = 0; i < width; ++i) row[i] = static_cast<float>(sum(i - half, i + half) / (2 * half + 1));
    std::copy(row.begin(), row.end(), r);
  }
}

void GeoGrid::finish() {
  if (width < 4 || height < 2 || values_m.size() != static_cast<std::size_t>(width) * height)
    throw Error("elevation grid " + size_str(width, height) + " is too small (need >= 4x2)");
  inv_dlon = 1.0 / dlon_deg;
  inv_dlat = 1.0 / dlat_deg;
  isotropic_rows();
  auto [lo, hi] = std::minmax_element(values_m.begin(), values_m.end());
  min_m = *lo;
  max_m = *hi;
  double a = 0, b = 0;
  for (int i = 0; i < width; ++i) {
    a += at(i, 0);
    b += at(i, height - 1);
  }
  pole_first_m = a / width;
  pole_last_m = b / width;
}

double GeoGrid::sample(double lat_deg, double lon_deg) const {
  double a, b;
  return sample(lat_deg, lon_deg, a, b);
}

namespace {
// Catmull-Rom derivative weights for fraction t.
inline void catmull_rom_d(double t, double w[4]) {
  double t2 = t * t;
  w[0] = 0.5 * (-3 * t2 + 4 * t - 1);
  w[1] = 0.5 * (9 * t2 - 10 * t);
  w[2] = 0.5 * (-9 * t2 + 8 * t + 1);
  w[3] = 0.5 * (3 * t2 - 2 * t);
}
}  // namespace

double GeoGrid::sample(double lat_deg, double lon_deg, double& d_col, double& d_row) const {
  double x = (lon_deg - lon_first_deg) * inv_dlon;  // finish() set the inverses
  double y = (lat_deg - lat_first_deg) * inv_dlat;
  int x0 = static_cast<int>(fast_floor(x));
  double fx = x - x0;
  double wx[4], dx[4];
  catmull_rom(fx, wx);
  catmull_rom_d(fx, dx);
  int cols[4];  // wrapped once, not per row
  cols[0] = wrap(x0 - 1, width);
  for (int k = 1; k < 4; ++k) cols[k] = cols[k - 1] + 1 == width ? 0 : cols[k - 1] + 1;
  auto row = [&](int j, double& d) {
    const float* r = &values_m[static_cast<std::size_t>(j) * width];
    double s = 0;
    d = 0;
    for (int k = 0; k < 4; ++k) {
      float v = r[cols[k]];
      s += wx[k] * v;
      d += dx[k] * v;
    }
    return s;
  };
  const double last = height - 1;
  if (y <= 0.0 || y >= last) {  // between the outermost row and its pole: blend into the pole
    bool first = y <= 0.0;
    int j = first ? 0 : height - 1;
    double y_pole = (((dlat_deg < 0) == first ? 90.0 : -90.0) - lat_first_deg) / dlat_deg;
    double span = first ? -y_pole : y_pole - last;  // >= 0
    double t = span > 0.0 ? std::clamp((first ? -y : y - last) / span, 0.0, 1.0) : 0.0;
    double dc;
    double r = row(j, dc);
    double pole = first ? pole_first_m : pole_last_m;
    d_col = (1 - t) * dc;
    d_row = span > 0.0 && t > 0.0 && t < 1.0 ? (pole - r) / span * (first ? -1.0 : 1.0) : 0.0;
    return r + t * (pole - r);
  }
  int y0 = static_cast<int>(fast_floor(y));
  double wy[4], dy[4];
  catmull_rom(y - y0, wy);
  catmull_rom_d(y - y0, dy);
  double s = 0;
  d_col = d_row = 0;
  for (int k = 0; k < 4; ++k) {
    double dc;
    double r = row(std::clamp(y0 - 1 + k, 0, height - 1), dc);
    s += wy[k] * r;
    d_col += wy[k] * dc;
    d_row += dy[k] * r;
  }
  return s;
}

GeoGrid load_png_dem(const std::filesystem::path& path, double scale, double offset,
                     Registration reg) {
  if (!std::isfinite(scale) || scale == 0.0 || !std::isfinite(offset))
    throw Error("DEM '" + path.string() + "': scale " + std::to_string(scale) + " / offset " +
                std::to_string(offset) + " must be finite and the scale non-zero");
  Image16 img = read_png16(path);
  if (img.width < 4 || img.height < 2 || (img.width != 2 * img.height && img.width != 2 * (img.height - 1)))
    throw Error("DEM '" + path.string() + "' is " + size_str(img.width, img.height) +
                "; an equirectangular DEM must be W x W/2 (cell or node) or W x (W/2 + 1) "
                "(node with both poles)");
  GeoGrid g;
  g.width = img.width;
  g.height = img.height;
  g.dlon_deg = 360.0 / g.width;
  if (reg == Registration::node) {
    g.dlat_deg = -(img.width == 2 * (img.height - 1) ? 180.0 / (g.height - 1) : 180.0 / g.height);
    g.lon_first_deg = -180.0;
    g.lat_first_deg = 90.0;
  } else {
    if (img.width != 2 * img.height)
      throw Error("DEM '" + path.string() + "' is " + size_str(img.width, img.height) +
                  "; a cell-registered DEM must be W x W/2");
    g.dlat_deg = -180.0 / g.height;
    g.lon_first_deg = -180.0 + 0.5 * g.dlon_deg;
    g.lat_first_deg = 90.0 + 0.5 * g.dlat_deg;
  }
  g.values_m.resize(img.data.size());
  for (std::size_t i = 0; i < img.data.size(); ++i)
    g.values_m[i] = static_cast<float>(img.data[i] * scale + offset);
  g.finish();
  return g;
}

GeoGrid load_pds_img(const std::filesystem::path& path, double scale, double offset) {
  std::vector<std::uint8_t> bytes = read_file_bytes(path);
  std::size_t start = 0;
  int width = 0, height = 0;
  static const char kLabel[] = "PDS_VERSION_ID";
  if (bytes.size() >= 14 && std::memcmp(bytes.data(), kLabel, 14) == 0) {
    // Attached label: find RECORD_BYTES, ^IMAGE (1-based record), LINES, LINE_SAMPLES.
    std::string head(bytes.begin(), bytes.begin() + std::min<std::size_t>(bytes.size(), 65536));
    auto field = [&](const std::string& key) -> long {
      auto p = head.find(key);
      if (p == std::string::npos) return -1;
      p = head.find('=', p);
      return p == std::string::npos ? -1 : std::strtol(head.c_str() + p + 1, nullptr, 10);
    };
    long rec = field("RECORD_BYTES"), img = field("^IMAGE");
    long lines = field("LINES"), samples = field("LINE_SAMPLES");
    if (rec <= 0 || img <= 0 || lines <= 0 || samples <= 0)
      throw Error("PDS image '" + path.string() +
                  "': attached label lacks RECORD_BYTES, ^IMAGE, LINES or LINE_SAMPLES");
    // Each field is bounded before it is multiplied: the image must start inside the file,
    // and sizes beyond 2^17 samples (finer than any MEGDR) are refused.
    const long kMaxSamples = 1L << 17;
    auto file_size = static_cast<unsigned long>(bytes.size());
    if (static_cast<unsigned long>(rec) > file_size || static_cast<unsigned long>(img - 1) > file_size / static_cast<unsigned long>(rec) ||
        lines > kMaxSamples || samples > kMaxSamples)
      throw Error("PDS image '" + path.string() + "': label says RECORD_BYTES = " + std::to_string(rec) +
                  ", ^IMAGE = " + std::to_string(img) + ", " + std::to_string(samples) + "x" +
                  std::to_string(lines) + ", which does not fit a " + std::to_string(bytes.size()) +
                  "-byte file (sizes at most " + std::to_string(kMaxSamples) + ")");
    height = static_cast<int>(lines);
    width = static_cast<int>(samples);
    start = static_cast<std::size_t>(rec) * static_cast<std::size_t>(img - 1);
  } else {
    std::size_t n = bytes.size() / 2;
    height = static_cast<int>(std::llround(std::sqrt(n / 2.0)));
    width = 2 * height;
    if (bytes.size() % 2 != 0 || static_cast<std::size_t>(width) * height != n || height < 2)
      throw Error("PDS image '" + path.string() + "' has " + std::to_string(bytes.size()) +
                  " bytes; a MEGDR .img is W*H big-endian int16 with W = 2H (e.g. 1440x720 = "
                  "2073600 bytes): truncated or not a MEGDR");
  }
  std::size_t need = static_cast<std::size_t>(width) * height * 2;
  if (width != 2 * height || height < 2 || bytes.size() < start + need)
    throw Error("PDS image '" + path.string() + "': label says " + size_str(width, height) +
                " at byte " + std::to_string(start) + " but the file has " +
                std::to_string(bytes.size()) + " bytes (need W = 2H and " +
                std::to_string(start + need) + " bytes)");
  GeoGrid g;
  g.width = width;
  g.height = height;
  g.dlon_deg = 360.0 / width;
  g.dlat_deg = -180.0 / height;
  g.lon_first_deg = 0.5 * g.dlon_deg;  // MEGDR column 0 starts at 0 deg E
  g.lat_first_deg = 90.0 + 0.5 * g.dlat_deg;
  g.values_m.resize(static_cast<std::size_t>(width) * height);
  const std::uint8_t* p = bytes.data() + start;
  for (std::size_t i = 0; i < g.values_m.size(); ++i) {
    auto v = static_cast<std::int16_t>((p[2 * i] << 8) | p[2 * i + 1]);
    g.values_m[i] = static_cast<float>(v * scale + offset);
  }
  g.finish();
  return g;
}

GeoGrid load_etopo5_netcdf(const std::filesystem::path& path) {
  auto fail = [&](const std::string& what, int status) -> Error {
    return Error("ETOPO5 netCDF '" + path.string() + "': " + what +
                 (status ? std::string(" (") + nc_strerror(status) + ")" : std::string()));
  };
  int nc = 0;
  if (int s = nc_open(path.c_str(), NC_NOWRITE, &nc)) throw fail("cannot open", s);
  struct Closer {
    int id;
    ~Closer() { nc_close(id); }
  } closer{nc};
  int var = 0;
  if (int s = nc_inq_varid(nc, "ROSE", &var)) throw fail("no variable ROSE", s);
  int ndims = 0, dims[NC_MAX_VAR_DIMS];
  nc_inq_varndims(nc, var, &ndims);
  if (ndims != 2) throw fail("ROSE has " + std::to_string(ndims) + " dimensions, need 2", 0);
  nc_inq_vardimid(nc, var, dims);
  std::size_t ny = 0, nx = 0;
  nc_inq_dimlen(nc, dims[0], &ny);
  nc_inq_dimlen(nc, dims[1], &nx);
  if (nx < 4 || ny < 2 || ny != nx / 2 + 1)
    throw fail("ROSE is " + std::to_string(ny) + "x" + std::to_string(nx) +
               "; expected (W/2 + 1) x W nodes, pole to pole", 0);
  // Coordinate variables say the order (Ferret's file runs south to north, 0 to 355 E).
  auto coord = [&](int dim, std::size_t idx) {
    char name[NC_MAX_NAME + 1];
    nc_inq_dimname(nc, dim, name);
    int cv = 0;
    double v = 0;
    if (nc_inq_varid(nc, name, &cv) == NC_NOERR) nc_get_var1_double(nc, cv, &idx, &v);
    return v;
  };
  double lat0 = coord(dims[0], 0), lat1 = coord(dims[0], ny - 1), lon0 = coord(dims[1], 0);
  if (std::abs(std::abs(lat0) - 90.0) > 1e-3 || std::abs(lat0 + lat1) > 1e-3)
    throw fail("latitudes run " + std::to_string(lat0) + ".." + std::to_string(lat1) +
               "; expected -90..90 or 90..-90", 0);
  GeoGrid g;
  g.width = static_cast<int>(nx);
  g.height = static_cast<int>(ny);
  g.values_m.resize(nx * ny);
  if (int s = nc_get_var_float(nc, var, g.values_m.data())) throw fail("cannot read ROSE", s);
  float fill = 0;
  bool has_fill = nc_get_att_float(nc, var, "_FillValue", &fill) == NC_NOERR;
  for (float v : g.values_m)
    if (!std::isfinite(v) || (has_fill && v == fill) || std::abs(v) > 20000.0f)
      throw fail("ROSE holds a missing or out-of-range value " + std::to_string(v), 0);
  g.dlon_deg = 360.0 / g.width;
  g.lon_first_deg = std::round(lon0 * 12.0) / 12.0;  // the file rounds 355.9167 to 359.92
  g.lat_first_deg = lat0;
  g.dlat_deg = (lat1 - lat0) / (g.height - 1);
  g.finish();
  return g;
}

GeoGrid load_dem(const std::filesystem::path& path, double scale, double offset, Registration reg) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".img") return load_pds_img(path, scale, offset == -32768.0 ? 0.0 : offset);
  if (ext == ".cdf" || ext == ".nc") return load_etopo5_netcdf(path);
  return load_png_dem(path, scale, offset, reg);
}

// ---------------------------------------------------------------------------------------
// HeightField

HeightField::HeightField(std::shared_ptr<const GeoGrid> grid, double radius_m, bool ocean,
                         DetailSettings detail, Lattice lattice, std::string source)
    : grid_(std::move(grid)), radius_m_(radius_m), ocean_(ocean), detail_(detail),
      lattice_(lattice), source_(std::move(source)) {
  if (!(radius_m_ > 1e3) || lattice_.tiles_x < 1 || lattice_.tiles_y < 1)
    throw Error("height field: radius " + std::to_string(radius_m_) + " m or tiles " +
                std::to_string(lattice_.tiles_x) + "x" + std::to_string(lattice_.tiles_y) +
                " out of range");
  // Detail starts where a lattice cell is finer than twice the data spacing.
  double spacing_m = grid_ ? grid_->dlon_deg * kPi / 180.0 * radius_m_ : node_size_m(6);
  first_octave_ = 0;
  while (node_size_m(first_octave_) > 2.0 * spacing_m && first_octave_ < 40) ++first_octave_;
  if (grid_) {
    inv_col_m_ = 1.0 / (grid_->dlon_deg * kPi / 180.0 * radius_m_);
    inv_row_m_ = 1.0 / (std::abs(grid_->dlat_deg) * kPi / 180.0 * radius_m_);
    min_m_ = grid_->min_m;
    max_m_ = grid_->max_m;
  } else {
    min_m_ = -6000.0f;
    max_m_ = 6000.0f;
  }
  for (int o = 0; o < kAmplitudeTable; ++o) amplitude_[o] = detail_.roughness * node_size_m(o);
  float d = static_cast<float>(detail_bound_m(first_octave_));
  min_m_ -= d;
  max_m_ += d;
}

double HeightField::node_size_m(int level) const {
  return (180.0 / lattice_.tiles_y) * kPi / 180.0 * radius_m_ / std::ldexp(1.0, level);
}

double HeightField::octave_amplitude_m(int octave) const {
  if (!detail_.enabled || octave < first_octave_) return 0.0;
  if (octave < kAmplitudeTable) return amplitude_[octave];
  return detail_.roughness * node_size_m(octave);
}

double HeightField::detail_bound_m(int octave) const {
  if (!detail_.enabled) return 0.0;
  octave = std::max(octave, first_octave_);
  // Geometric series, |noise| <= 1, at the largest ruggedness.
  return 2.0 * kRuggedMax * detail_.roughness * node_size_m(octave);
}

double HeightField::ruggedness(double lat_deg, double lon_deg) const {
  if (!grid_) return 1.0;
  double dc, dr;
  grid_->sample(lat_deg, lon_deg, dc, dr);
  return ruggedness_from(lat_deg, dc, dr);
}

double HeightField::ruggedness_from(double lat_deg, double dc, double dr) const {
  // Slopes from the per-sample derivatives (the metres a sample step spans precomputed).
  // The points a node samples come row by row: remember the last row's cosine.
  thread_local double last_lat = 1000.0, last_inv_cos = 1.0;
  if (lat_deg != last_lat) last_lat = lat_deg, last_inv_cos = 1.0 / std::max(std::cos(lat_deg * kPi / 180.0), 0.05);
  double ge = dc * inv_col_m_ * last_inv_cos;
  double gn = dr * inv_row_m_;
  return std::clamp(std::sqrt(ge * ge + gn * gn) * (1.0 / kRuggedSlope), kRuggedMin, kRuggedMax);
}

namespace {
// The lattice hash is finish(i * K1 ^ (j + K) * K2 ^ c * K3); noise() shares the products.
inline std::uint32_t hash_finish(std::uint32_t h) {
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}
inline double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
// 16 unit gradients (x and y apart, for the four-octave path's gathers), no trigonometry per call.
alignas(32) constexpr double kGradX[16] = {1, 0.92388, 0.70711, 0.38268, 0, -0.38268, -0.70711, -0.92388,
                                           -1, -0.92388, -0.70711, -0.38268, 0, 0.38268, 0.70711, 0.92388};
alignas(32) constexpr double kGradY[16] = {0, 0.38268, 0.70711, 0.92388, 1, 0.92388, 0.70711, 0.38268,
                                           0, -0.38268, -0.70711, -0.92388, -1, -0.92388, -0.70711, -0.38268};
}  // namespace

namespace {
// Gradient noise on the integer lattice, period tiles_x * 2^octave in u (longitude); inline
// so that detail_m's octaves overlap in the pipeline.
inline double gradient_noise(int octave, double u, double v, int tiles_x, std::uint32_t seed) {
  const std::int64_t period = static_cast<std::int64_t>(tiles_x) << octave;
  double fu = fast_floor(u), fv = fast_floor(v);
  double tu = u - fu, tv = v - fv;
  auto iu = static_cast<std::int64_t>(fu), iv = static_cast<std::int64_t>(fv);
  if (iu < 0 || iu >= period) {  // wrapped once (u is within one period but at the seam)
    iu %= period;
    if (iu < 0) iu += period;
  }
  const std::int64_t iu1 = iu + 1 == period ? 0 : iu + 1;
  // The hash's three products, each computed once for the cell's two columns and rows.
  const std::uint32_t a0 = static_cast<std::uint32_t>(iu) * 0x9E3779B1u, a1 = static_cast<std::uint32_t>(iu1) * 0x9E3779B1u;
  const std::uint32_t b0 = (static_cast<std::uint32_t>(iv) + 0x7F4A7C15u) * 0x85EBCA77u;
  const std::uint32_t b1 = (static_cast<std::uint32_t>(iv + 1) + 0x7F4A7C15u) * 0x85EBCA77u;
  const std::uint32_t c = (static_cast<std::uint32_t>(octave) * 131u + seed) * 0xC2B2AE3Du;
  auto grad = [&](std::uint32_t ab, double dx, double dy) {
    const std::uint32_t h = hash_finish(ab ^ c) >> 28;
    return kGradX[h] * dx + kGradY[h] * dy;
  };
  double n00 = grad(a0 ^ b0, tu, tv), n10 = grad(a1 ^ b0, tu - 1, tv);
  double n01 = grad(a0 ^ b1, tu, tv - 1), n11 = grad(a1 ^ b1, tu - 1, tv - 1);
  double su = fade(tu), sv = fade(tv);
  double a = n00 + su * (n10 - n00), b = n01 + su * (n11 - n01);
  return 1.41 * (a + sv * (b - a));
}

#if !defined(ORRERY_NO_SIMD) && defined(__x86_64__) && defined(__GNUC__)
#define ORRERY_NOISE_X4 1
// Octaves o .. o + 3 of gradient_noise at (u0 2^o, v0 2^o) at once (AVX2, chosen at run
// time): lane by lane the scalar routine's operations in its order, with no fused
// multiply-add, so the same bits (GlslCpu-style test: HeightField.FourOctavesAtOnceAreTheScalarNoise).
// Returns false, writing nothing, where a lane would need the period's wrap (the seam) or
// leaves int32; the caller then takes the scalar routine.
#define ORRERY_AVX2 __attribute__((target("avx2"))) inline
// fast_floor, four lanes: the truncation, less one where it is above (x >= 0 here).
ORRERY_AVX2 __m256d floor_x4(__m256d x) {
  const __m256d t = _mm256_cvtepi32_pd(_mm256_cvttpd_epi32(x));
  return _mm256_sub_pd(t, _mm256_and_pd(_mm256_cmp_pd(t, x, _CMP_GT_OQ), _mm256_set1_pd(1.0)));
}
// fade: t * t * t * (t * (t * 6 - 15) + 10), left to right.
ORRERY_AVX2 __m256d fade_x4(__m256d t) {
  const __m256d inner = _mm256_add_pd(
      _mm256_mul_pd(t, _mm256_sub_pd(_mm256_mul_pd(t, _mm256_set1_pd(6.0)), _mm256_set1_pd(15.0))), _mm256_set1_pd(10.0));
  return _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(t, t), t), inner);
}
// grad: hash_finish(ab ^ c)'s top four bits pick the gradient, dotted with (dx, dy).
ORRERY_AVX2 __m256d grad_x4(__m128i ab, __m128i c, __m256d dx, __m256d dy) {
  __m128i h = _mm_xor_si128(ab, c);
  h = _mm_xor_si128(h, _mm_srli_epi32(h, 15));
  h = _mm_mullo_epi32(h, _mm_set1_epi32(0x2C1B3C6D));
  h = _mm_xor_si128(h, _mm_srli_epi32(h, 12));
  h = _mm_mullo_epi32(h, _mm_set1_epi32(0x297A2D39));
  h = _mm_xor_si128(h, _mm_srli_epi32(h, 15));
  h = _mm_srli_epi32(h, 28);
  // The masked form with a zero source: the plain one's undefined source reads as
  // uninitialised to GCC 12 (-Wmaybe-uninitialized).
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), z = _mm256_setzero_pd();
  const __m256d gx = _mm256_mask_i32gather_pd(z, kGradX, h, all, 8), gy = _mm256_mask_i32gather_pd(z, kGradY, h, all, 8);
  return _mm256_add_pd(_mm256_mul_pd(gx, dx), _mm256_mul_pd(gy, dy));
}
__attribute__((target("avx2"))) bool gradient_noise_x4(int o, double u0, double v0, int tiles_x, std::uint32_t seed,
                                                       double out[4]) {
  const __m256d s = _mm256_set_pd(pow2(o + 3), pow2(o + 2), pow2(o + 1), pow2(o));
  const __m256d u = _mm256_mul_pd(_mm256_set1_pd(u0), s), v = _mm256_mul_pd(_mm256_set1_pd(v0), s);
  const __m256d lim = _mm256_set1_pd(2147483000.0), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d period = _mm256_mul_pd(_mm256_set1_pd(static_cast<double>(tiles_x)), s);  // exact
  const __m256d ok = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(u, zero, _CMP_GE_OQ), _mm256_cmp_pd(u, lim, _CMP_LT_OQ)),
                                   _mm256_and_pd(_mm256_cmp_pd(v, zero, _CMP_GE_OQ), _mm256_cmp_pd(v, lim, _CMP_LT_OQ)));
  if (_mm256_movemask_pd(ok) != 0xF) return false;
  const __m256d fu = floor_x4(u), fv = floor_x4(v);
  if (_mm256_movemask_pd(_mm256_cmp_pd(fu, period, _CMP_LT_OQ)) != 0xF) return false;  // the seam: wrap
  const __m256d tu = _mm256_sub_pd(u, fu), tv = _mm256_sub_pd(v, fv);
  const __m256d fu1 = _mm256_add_pd(fu, one);
  const __m256d fu1w = _mm256_andnot_pd(_mm256_cmp_pd(fu1, period, _CMP_EQ_OQ), fu1);  // iu + 1 == period: 0
  const __m128i iu = _mm256_cvttpd_epi32(fu), iu1 = _mm256_cvttpd_epi32(fu1w), iv = _mm256_cvttpd_epi32(fv);
  const __m128i k1 = _mm_set1_epi32(static_cast<int>(0x9E3779B1u)), k2 = _mm_set1_epi32(static_cast<int>(0x85EBCA77u));
  const __m128i koff = _mm_set1_epi32(0x7F4A7C15);
  const __m128i a0 = _mm_mullo_epi32(iu, k1), a1 = _mm_mullo_epi32(iu1, k1);
  const __m128i b0 = _mm_mullo_epi32(_mm_add_epi32(iv, koff), k2);
  const __m128i b1 = _mm_mullo_epi32(_mm_add_epi32(_mm_add_epi32(iv, _mm_set1_epi32(1)), koff), k2);
  const __m128i oct = _mm_add_epi32(_mm_set1_epi32(o), _mm_set_epi32(3, 2, 1, 0));
  const __m128i c = _mm_mullo_epi32(_mm_add_epi32(_mm_mullo_epi32(oct, _mm_set1_epi32(131)), _mm_set1_epi32(static_cast<int>(seed))),
                                    _mm_set1_epi32(static_cast<int>(0xC2B2AE3Du)));
  const __m256d tu_1 = _mm256_sub_pd(tu, one), tv_1 = _mm256_sub_pd(tv, one);
  const __m256d n00 = grad_x4(_mm_xor_si128(a0, b0), c, tu, tv), n10 = grad_x4(_mm_xor_si128(a1, b0), c, tu_1, tv);
  const __m256d n01 = grad_x4(_mm_xor_si128(a0, b1), c, tu, tv_1), n11 = grad_x4(_mm_xor_si128(a1, b1), c, tu_1, tv_1);
  const __m256d su = fade_x4(tu), sv = fade_x4(tv);
  const __m256d a = _mm256_add_pd(n00, _mm256_mul_pd(su, _mm256_sub_pd(n10, n00)));
  const __m256d b = _mm256_add_pd(n01, _mm256_mul_pd(su, _mm256_sub_pd(n11, n01)));
  _mm256_storeu_pd(out, _mm256_mul_pd(_mm256_set1_pd(1.41), _mm256_add_pd(a, _mm256_mul_pd(sv, _mm256_sub_pd(b, a)))));
  return true;
}
const bool kHasAvx2 = __builtin_cpu_supports("avx2");
#undef ORRERY_AVX2
#endif
}  // namespace

double HeightField::noise(int octave, double u, double v) const {
  return gradient_noise(octave, u, v, lattice_.tiles_x, detail_.seed);
}

double HeightField::detail_scale(double lat_deg) {
  if (std::abs(lat_deg) <= 60.0) return 1.0;  // 2 cos(60 deg) = 1: no trigonometry
  return std::min(1.0, 2.0 * std::cos(std::min(std::abs(lat_deg), 90.0) * kPi / 180.0));
}

double HeightField::detail_m(double u0, double v0, int from, int to, double& ridged) const {
  return detail_m_by(u0, v0, from, to, ridged, true);
}

double HeightField::detail_m_by(double u0, double v0, int from, int to, double& ridged, bool four_at_once) const {
  ridged = 0.0;
  if (!detail_.enabled || to < std::max(from, first_octave_)) return 0.0;
  double h = 0, r = 0;
  const int o0 = std::max(from, first_octave_);
  int o = o0;
  auto add = [&](int oct, double n) {  // in octave order, whichever routine gave n
    const double amp = oct < kAmplitudeTable ? amplitude_[oct] : detail_.roughness * node_size_m(oct);
    h += amp * n;
    r -= amp * std::abs(n);  // ridged: crests along the noise's zero lines, 0 on its lattice too
  };
#ifdef ORRERY_NOISE_X4
  if (four_at_once && kHasAvx2) {
    double n4[4];
    while (o + 3 <= to && gradient_noise_x4(o, u0, v0, lattice_.tiles_x, detail_.seed, n4)) {
      for (int q = 0; q < 4; ++q) add(o + q, n4[q]);
      o += 4;
    }
  }
#else
  (void)four_at_once;
#endif
  for (double s = pow2(o); o <= to; ++o, s *= 2.0) add(o, gradient_noise(o, u0 * s, v0 * s, lattice_.tiles_x, detail_.seed));
  const double scale = detail_scale(90.0 - v0 * (180.0 / lattice_.tiles_y));
  ridged = r * scale;
  return h * scale;
}

namespace {
// 3-D gradient noise in [-1, 1] (12 cube-edge gradients, quintic fade), for the procedural
// base: sampled on the unit sphere it has no preferred direction, no seam and no pole.
inline double gradient_noise_3d(double x, double y, double z, std::uint32_t seed) {
  double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  double tx = x - fx, ty = y - fy, tz = z - fz;
  auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy), iz = static_cast<std::int32_t>(fz);
  static const double g[12][3] = {{1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1}, {-1, 0, 1},
                                  {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1}, {0, 1, -1}, {0, -1, -1}};
  auto dot = [&](int dx, int dy, int dz) {
    std::uint32_t h = static_cast<std::uint32_t>(ix + dx) * 0x9E3779B1u ^
                      (static_cast<std::uint32_t>(iy + dy) + 0x7F4A7C15u) * 0x85EBCA77u ^
                      (static_cast<std::uint32_t>(iz + dz) + 0x165667B1u) * 0xC2B2AE3Du ^ seed * 0x27D4EB2Fu;
    const double* gv = g[hash_finish(h) % 12u];
    return gv[0] * (tx - dx) + gv[1] * (ty - dy) + gv[2] * (tz - dz);
  };
  double u = fade(tx), v = fade(ty), w = fade(tz);
  auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
  double x00 = lerp(dot(0, 0, 0), dot(1, 0, 0), u), x10 = lerp(dot(0, 1, 0), dot(1, 1, 0), u);
  double x01 = lerp(dot(0, 0, 1), dot(1, 0, 1), u), x11 = lerp(dot(0, 1, 1), dot(1, 1, 1), u);
  return std::clamp(lerp(lerp(x00, x10, v), lerp(x01, x11, v), w), -1.0, 1.0);
}
}  // namespace

double HeightField::base_m(double lat_deg, double lon_deg) const {
  if (grid_) return grid_->sample(lat_deg, lon_deg);
  // Procedural planet: fBm continents in 3-D on the unit sphere (octaves 0..first-1 of the
  // detail lattice's wavelengths), shifted so that about a third of the surface is land.
  // Each octave is rotated and offset on its own, so no octave's lattice lines up with
  // another's or with the lat/lon lattice (no grid of diamonds, no seam, no pole pinch).
  const double lat = lat_deg * kPi / 180.0, lon = lon_deg * kPi / 180.0;
  const double c = std::cos(lat);
  double p[3] = {c * std::cos(lon), c * std::sin(lon), std::sin(lat)};
  double h = 0, amp = 4500.0, freq = 1.7;
  for (int o = 0; o < std::max(first_octave_, 1); ++o, amp *= 0.5, freq *= 2.03) {
    // A fixed rotation per octave (about an axis that changes with o), then an offset.
    const double a = 0.9 + 1.3 * o, ca = std::cos(a), sa = std::sin(a);
    double q0 = ca * p[0] - sa * p[1], q1 = sa * p[0] + ca * p[1], q2 = p[2];
    double r1 = ca * q1 - sa * q2, r2 = sa * q1 + ca * q2;
    h += amp * gradient_noise_3d(freq * q0 + 17.31 * o + 0.37, freq * r1 + 5.77 * o + 0.71, freq * r2 + 11.13 * o + 0.13,
                                 detail_.seed + 64u + static_cast<std::uint32_t>(o));
  }
  return h - 900.0;
}

double HeightField::base_and_detail(double lat_deg, double lon_deg, double detail, double ridged) const {
  if (!grid_) return base_m(lat_deg, lon_deg) + detail;
  if (detail == 0.0 && ridged == 0.0) return grid_->sample(lat_deg, lon_deg);
  double dc, dr;  // one bicubic sample gives the height and the ruggedness
  double b = grid_->sample(lat_deg, lon_deg, dc, dr);
  const double rug = ruggedness_from(lat_deg, dc, dr);
  // Steep data turns the detail ridged: sharp crests, not rolling hills. Both forms vanish
  // on their octave's lattice and share its bound.
  const double w = std::clamp((rug - kRuggedRidged) / (kRuggedMax - kRuggedRidged), 0.0, 1.0);
  const double h = b + rug * (detail + w * (ridged - detail));
  // Land stays land: the ridged form only carves down, and an Alpine valley carved below
  // sea level would be drawn as a lake. Pointwise (a pure function of the point, so no
  // cracks), only ever raising (the bounds hold), and a no-op on the lattice (detail 0).
  return ocean_ && b > 0.0 ? std::max(h, 0.5 * b) : h;
}

double HeightField::height_m(double lat_deg, double lon_deg, int max_octave) const {
  double u0 = (lon_deg + 180.0) / 360.0 * lattice_.tiles_x;
  double v0 = (90.0 - lat_deg) / 180.0 * lattice_.tiles_y;
  double ridged;
  const double d = detail_m(u0, v0, first_octave_, max_octave, ridged);
  return base_and_detail(lat_deg, lon_deg, d, ridged);
}

double HeightField::height_at_lattice(std::int64_t gi, std::int64_t gj, int levels) const {
  const std::int64_t nx = static_cast<std::int64_t>(lattice_.tiles_x) << levels;
  const std::int64_t ny = static_cast<std::int64_t>(lattice_.tiles_y) << levels;
  gi %= nx;
  if (gi < 0) gi += nx;
  if (gj <= 0 || gj >= ny) gi = 0;  // the poles are one point
  int tz = std::min(gi ? std::countr_zero(static_cast<std::uint64_t>(gi)) : 64,
                    gj ? std::countr_zero(static_cast<std::uint64_t>(gj)) : 64);
  int birth = levels - tz - 1;  // level of the node this point is the centre/midpoint of
  double scale = pow2(-levels);
  double u0 = static_cast<double>(gi) * scale, v0 = static_cast<double>(gj) * scale;
  double lat = 90.0 - v0 * (180.0 / lattice_.tiles_y);
  double lon = -180.0 + u0 * (360.0 / lattice_.tiles_x);
  double ridged;
  const double d = detail_m(u0, v0, first_octave_, birth, ridged);
  return base_and_detail(lat, lon, d, ridged);
}

}  // namespace orrery::terrain
