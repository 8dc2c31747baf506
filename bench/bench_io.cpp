// SPDX-License-Identifier: MIT
// Reading marker files at the speed of the disk: Kiip's C3D and TRC readers (whole file,
// and the streaming readers frame by frame), each on a file in the page cache,
// beside a plain reference reader written here the first way that comes to mind (one
// ifstream read, a memcpy and a push_back per coordinate for C3D; getline, a stringstream
// and std::stod per cell for TRC). Inputs: a take like `kiip synth --rate 240 --gym 20
// --performance 40 --dropout 0.02`: 62 markers, 14,400 frames, 2 % of the samples missing,
// float coordinates in millimetres (14.3 MB of C3D). At start-up the binary checks that
// every reader gives Kiip's whole-file result, sample for sample, and aborts otherwise.
#include <benchmark/benchmark.h>

#include <kiip/io/c3d.hpp>
#include <kiip/io/trc.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

constexpr std::size_t kMarkers = 62;
constexpr std::size_t kFrames = 14400;

kiip::io::MarkerTrajectories makeTake() {
  kiip::io::MarkerTrajectories t;
  t.rate = 240.0;
  t.units = "mm";
  for (std::size_t m = 0; m < kMarkers; ++m) t.labels.push_back("marker_" + std::to_string(m));
  t.resize(kFrames);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> base(kMarkers * 3);
  for (double& b : base) b = 800.0 * u(rng);
  for (std::size_t f = 0; f < kFrames; ++f)
    for (std::size_t m = 0; m < kMarkers; ++m) {
      if (rng() % 50 == 0) continue;  // 2 % missing
      const double phase = static_cast<double>(f) / 240.0 + static_cast<double>(m);
      for (std::size_t a = 0; a < 3; ++a)  // float values, as a C3D file holds them
        t.xyz[(f * kMarkers + m) * 3 + a] =
            static_cast<float>(base[m * 3 + a] + 300.0 * std::sin(phase * (1.0 + static_cast<double>(a))) + 0.5 * u(rng));
    }
  return t;
}

std::string tempPath(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("kiip_bench_io_") + std::to_string(getpid()) + "_" + name)).string();
}

struct Files {
  std::string c3d, trc;
  std::size_t c3dBytes = 0, trcBytes = 0;
  kiip::io::MarkerTrajectories take;
  Files() {
    take = makeTake();
    c3d = tempPath("take.c3d");
    trc = tempPath("take.trc");
    kiip::io::writeC3d(c3d, take);
    kiip::io::writeTrc(trc, take);
    c3dBytes = std::filesystem::file_size(c3d);
    trcBytes = std::filesystem::file_size(trc);
  }
  ~Files() {
    std::filesystem::remove(c3d);
    std::filesystem::remove(trc);
  }
};

const Files& files() {
  static const Files f;
  return f;
}

namespace reference {

// A C3D reader as a first implementation would be: Intel processor and float points only,
// the header for the layout, the parameter section walked for POINT:LABELS.
kiip::io::MarkerTrajectories readC3d(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto u16 = [&](std::size_t at) {
    std::uint16_t v;
    std::memcpy(&v, bytes.data() + at, 2);
    return static_cast<std::size_t>(v);
  };
  const auto f32 = [&](std::size_t at) {
    float v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  kiip::io::MarkerTrajectories t;
  const std::size_t param_at = (static_cast<unsigned char>(bytes[0]) - 1) * 512;
  const std::size_t points = u16(2), first = u16(6), last = u16(8), analog = u16(4);
  const std::size_t data_at = (u16(16) - 1) * 512;
  t.rate = f32(20);
  t.firstFrame = static_cast<std::int64_t>(first);
  // Parameter records: name length, group id, name, offset to the next, then the data.
  std::size_t at = param_at + 4;
  int point_group = 0;
  while (true) {
    const int len = static_cast<signed char>(bytes[at]);
    const int id = static_cast<signed char>(bytes[at + 1]);
    if (len == 0) break;
    const std::string name(bytes.data() + at + 2, static_cast<std::size_t>(std::abs(len)));
    const std::size_t next_at = at + 2 + static_cast<std::size_t>(std::abs(len));
    const std::size_t next = u16(next_at);
    if (id < 0 && name == "POINT") point_group = -id;
    if (id == point_group && (name == "LABELS" || name == "UNITS")) {
      std::size_t p = next_at + 2;
      const int type = static_cast<signed char>(bytes[p]);
      const int dims = bytes[p + 1];
      p += 2;
      std::vector<std::size_t> dim;
      for (int d = 0; d < dims; ++d) dim.push_back(static_cast<unsigned char>(bytes[p++]));
      if (type == -1 && dims >= 1) {
        const std::size_t width = dim[0], count = dims > 1 ? dim[1] : 1;
        for (std::size_t k = 0; k < count; ++k) {
          std::string s(bytes.data() + p + k * width, width);
          while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
          if (name == "LABELS") t.labels.push_back(s);
          else if (k == 0) t.units = s;
        }
      }
    }
    if (next == 0) break;
    at = next_at + next;
  }
  const std::size_t frames = last - first + 1;
  const std::size_t frame_bytes = (points * 4 + analog) * 4;
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < points; ++m) {
      const std::size_t p = data_at + f * frame_bytes + m * 16;
      const float x = f32(p), y = f32(p + 4), z = f32(p + 8), residual = f32(p + 12);
      const bool valid = residual >= 0.0f && !(x == 0.0f && y == 0.0f && z == 0.0f);
      for (float v : {x, y, z}) t.xyz.push_back(valid ? v : std::nan(""));
    }
  return t;
}

// A TRC reader as a first implementation would be: getline, split at tabs with a
// stringstream, std::stod per cell.
kiip::io::MarkerTrajectories readTrc(const std::string& path) {
  std::ifstream in(path);
  kiip::io::MarkerTrajectories t;
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::getline(in, line);
  {
    std::stringstream cells(line);
    std::string cell;
    std::getline(cells, cell, '\t');
    t.rate = std::stod(cell);
    for (int k = 0; k < 4; ++k) std::getline(cells, cell, '\t');
    t.units = cell;
  }
  std::getline(in, line);
  {
    std::stringstream cells(line);
    std::string cell;
    std::getline(cells, cell, '\t');
    std::getline(cells, cell, '\t');
    while (std::getline(cells, cell, '\t'))
      if (!cell.empty()) t.labels.push_back(cell);
  }
  std::getline(in, line);
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream cells(line);
    std::string cell;
    std::getline(cells, cell, '\t');
    if (first) t.firstFrame = std::stoll(cell);
    first = false;
    std::getline(cells, cell, '\t');
    for (std::size_t k = 0; k < 3 * t.labels.size(); ++k) {
      if (!std::getline(cells, cell, '\t') || cell.empty()) {
        t.xyz.push_back(std::nan(""));
        continue;
      }
      t.xyz.push_back(std::stod(cell));
    }
  }
  return t;
}

}  // namespace reference

bool same(const kiip::io::MarkerTrajectories& a, const kiip::io::MarkerTrajectories& b) {
  if (a.labels != b.labels || a.xyz.size() != b.xyz.size() || a.rate != b.rate || a.units != b.units) return false;
  for (std::size_t i = 0; i < a.xyz.size(); ++i)
    if (!(a.xyz[i] == b.xyz[i] || (std::isnan(a.xyz[i]) && std::isnan(b.xyz[i])))) return false;
  return true;
}

void checkAgreement() {
  const Files& f = files();
  const auto kiip_c3d = kiip::io::readC3d(f.c3d).trajectories;
  const auto check = [](bool ok, const char* what) {
    if (ok) return;
    std::fprintf(stderr, "bench_io: %s disagrees with the whole-file C3D reader\n", what);
    std::abort();
  };
  check(same(kiip_c3d, f.take), "the generated take");
  check(same(reference::readC3d(f.c3d), kiip_c3d), "reference::readC3d");
  check(same(kiip::io::readTrc(f.trc), kiip_c3d), "readTrc");
  check(same(reference::readTrc(f.trc), kiip_c3d), "reference::readTrc");
  kiip::io::C3dStreamReader stream(f.c3d);
  std::vector<double> xyz(kMarkers * 3);
  bool ok = true;
  for (std::size_t k = 0; stream.next(std::span<double>(xyz)); ++k)
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      const double r = kiip_c3d.xyz[k * xyz.size() + i];
      ok = ok && (xyz[i] == r || (std::isnan(r) && std::isnan(xyz[i])));
    }
  check(ok, "C3dStreamReader");
  kiip::io::TrcStreamReader trc_stream(f.trc);
  ok = true;
  std::size_t trc_frames = 0;
  for (; trc_stream.next(std::span<double>(xyz)); ++trc_frames)
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      const double r = kiip_c3d.xyz[trc_frames * xyz.size() + i];
      ok = ok && (xyz[i] == r || (std::isnan(r) && std::isnan(xyz[i])));
    }
  check(ok && trc_frames == kFrames, "TrcStreamReader");
  std::fprintf(stderr, "bench_io: C3D %zu bytes, TRC %zu bytes, %zu frames x %zu markers; all readers agree\n",
               f.c3dBytes, f.trcBytes, kFrames, kMarkers);
}

void BM_C3d_Kiip_ReadWhole(benchmark::State& state) {
  const Files& f = files();
  for (auto _ : state) {
    auto file = kiip::io::readC3d(f.c3d);
    benchmark::DoNotOptimize(file.trajectories.xyz.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f.c3dBytes));
}
BENCHMARK(BM_C3d_Kiip_ReadWhole)->Unit(benchmark::kMillisecond);

void BM_C3d_Kiip_Stream(benchmark::State& state) {
  const Files& f = files();
  std::vector<double> xyz(kMarkers * 3);
  for (auto _ : state) {
    kiip::io::C3dStreamReader reader(f.c3d);
    double sum = 0.0;
    while (reader.next(std::span<double>(xyz))) sum += xyz[0];
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f.c3dBytes));
}
BENCHMARK(BM_C3d_Kiip_Stream)->Unit(benchmark::kMillisecond);

void BM_C3d_Reference(benchmark::State& state) {
  const Files& f = files();
  for (auto _ : state) {
    auto t = reference::readC3d(f.c3d);
    benchmark::DoNotOptimize(t.xyz.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f.c3dBytes));
}
BENCHMARK(BM_C3d_Reference)->Unit(benchmark::kMillisecond);

void BM_Trc_Kiip(benchmark::State& state) {
  const Files& f = files();
  for (auto _ : state) {
    auto t = kiip::io::readTrc(f.trc);
    benchmark::DoNotOptimize(t.xyz.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f.trcBytes));
}
BENCHMARK(BM_Trc_Kiip)->Unit(benchmark::kMillisecond);

void BM_Trc_Kiip_Stream(benchmark::State& state) {
  const Files& f = files();
  std::vector<double> xyz(kMarkers * 3);
  for (auto _ : state) {
    kiip::io::TrcStreamReader reader(f.trc);
    double sum = 0.0;
    while (reader.next(std::span<double>(xyz))) sum += xyz[0];
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f.trcBytes));
}
BENCHMARK(BM_Trc_Kiip_Stream)->Unit(benchmark::kMillisecond);

void BM_Trc_Reference(benchmark::State& state) {
  const Files& f = files();
  for (auto _ : state) {
    auto t = reference::readTrc(f.trc);
    benchmark::DoNotOptimize(t.xyz.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * f.trcBytes));
}
BENCHMARK(BM_Trc_Reference)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  checkAgreement();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
