// Speed of reading the real formats, beside a plain cv::imread of the same
// pixels as a 16-bit PNG (issue 10). Files: the real HRIT segments of
// tests/data/realdata (provenance in its README) and a 5424 x 5424 GOES-R ABI
// netCDF-4 written here once with libnetcdf (the full-disk 2 km grid).
//   build/tests/bench/limbus_bench_readers --benchmark_repetitions=3
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <netcdf.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "limbus/io/image_input.h"

namespace {

namespace fs = std::filesystem;

fs::path Real(const std::string& name) { return fs::path(LIMBUS_SOURCE_DIR) / "tests/data/realdata" / name; }
const std::vector<fs::path> kMsg = {Real("H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__"),
                                    Real("H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__"),
                                    Real("H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__")};
const std::vector<fs::path> kHimawari = {Real("IMG_DK01B11_202009201110_010.hrit.bz2")};

// A full-disk 5424 x 5424 ABI file (Rad, x, y, projection, band, time); written once.
const fs::path& AbiFile() {
  static const fs::path path = [] {
    const fs::path p = fs::temp_directory_path() / "limbus_bench_abi_5424.nc";
    const size_t n = 5424;
    int nc = 0, dy = 0, dx = 0, rad = 0, vx = 0, vy = 0, proj = 0, wl = 0;
    nc_create(p.c_str(), NC_NETCDF4 | NC_CLOBBER, &nc);
    nc_def_dim(nc, "y", n, &dy);
    nc_def_dim(nc, "x", n, &dx);
    const int dims[2] = {dy, dx};
    nc_def_var(nc, "Rad", NC_SHORT, 2, dims, &rad);
    nc_put_att_text(nc, rad, "_Unsigned", 4, "true");
    nc_def_var(nc, "x", NC_SHORT, 1, &dx, &vx);
    nc_def_var(nc, "y", NC_SHORT, 1, &dy, &vy);
    const float xs = 5.6e-5f, xo = -0.151844f, ys = -5.6e-5f, yo = 0.151844f;
    nc_put_att_float(nc, vx, "scale_factor", NC_FLOAT, 1, &xs);
    nc_put_att_float(nc, vx, "add_offset", NC_FLOAT, 1, &xo);
    nc_put_att_float(nc, vy, "scale_factor", NC_FLOAT, 1, &ys);
    nc_put_att_float(nc, vy, "add_offset", NC_FLOAT, 1, &yo);
    nc_def_var(nc, "goes_imager_projection", NC_INT, 0, nullptr, &proj);
    const double h = 35786023.0, a = 6378137.0, b = 6356752.31414, lon = -75.0;
    nc_put_att_double(nc, proj, "perspective_point_height", NC_DOUBLE, 1, &h);
    nc_put_att_double(nc, proj, "semi_major_axis", NC_DOUBLE, 1, &a);
    nc_put_att_double(nc, proj, "semi_minor_axis", NC_DOUBLE, 1, &b);
    nc_put_att_double(nc, proj, "longitude_of_projection_origin", NC_DOUBLE, 1, &lon);
    nc_put_att_text(nc, proj, "sweep_angle_axis", 1, "x");
    nc_def_var(nc, "band_wavelength", NC_FLOAT, 0, nullptr, &wl);
    nc_put_att_text(nc, NC_GLOBAL, "time_coverage_start", 22, "2017-09-26T18:00:41.6Z");
    nc_enddef(nc);
    std::vector<unsigned short> values(n * n);
    for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<unsigned short>((i * 7) % 4000);
    std::vector<short> index(n);
    for (size_t i = 0; i < n; ++i) index[i] = static_cast<short>(i);
    nc_put_var_ushort(nc, rad, values.data());
    nc_put_var_short(nc, vx, index.data());
    nc_put_var_short(nc, vy, index.data());
    const float w = 10.33f;
    nc_put_var_float(nc, wl, &w);
    nc_close(nc);
    return p;
  }();
  return path;
}

// The same pixels as a 16-bit PNG, for cv::imread.
fs::path AsPng(const std::vector<fs::path>& files, const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("limbus_bench_" + name + ".png");
  if (!fs::exists(p)) cv::imwrite(p.string(), limbus::ReadImagePixels(files));
  return p;
}

void BM_Read(benchmark::State& state, const std::vector<fs::path>& files, const char* label) {
  cv::setNumThreads(1);
  for (auto _ : state) benchmark::DoNotOptimize(limbus::ReadImageInput(files).image.data);
  state.SetLabel(label);
}
void BM_Imread(benchmark::State& state, const std::vector<fs::path>& files, const std::string& name) {
  cv::setNumThreads(1);
  const fs::path png = AsPng(files, name);
  for (auto _ : state) benchmark::DoNotOptimize(cv::imread(png.string(), cv::IMREAD_UNCHANGED).data);
  state.SetLabel("cv::imread of the same pixels as a 16-bit PNG");
}

BENCHMARK_CAPTURE(BM_Read, MsgTwoSegmentsAndPrologue, kMsg, "EUMETSAT HRIT, 3712 x 928, 10-bit")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Imread, MsgPng, kMsg, "msg")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Read, HimawariBzip2Segment, kHimawari, "JMA HRIT bzip2, 2750 x 275, 16-bit")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Imread, HimawariPng, kHimawari, "himawari")->Unit(benchmark::kMillisecond);
void BM_ReadAbi(benchmark::State& state) { BM_Read(state, {AbiFile()}, "GOES-R ABI netCDF-4, 5424 x 5424"); }
BENCHMARK(BM_ReadAbi)->Unit(benchmark::kMillisecond);
void BM_ImreadAbi(benchmark::State& state) { BM_Imread(state, {AbiFile()}, "abi"); }
BENCHMARK(BM_ImreadAbi)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
