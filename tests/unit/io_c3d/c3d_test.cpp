// SPDX-License-Identifier: MIT
// C3D reader and writer on synthetic files. The files are built here by a byte writer of
// the test's own (not the library's encoder), in all three processor formats, so the
// reader is checked against an independent encoding of known values.
#include <boost/test/unit_test.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "allocation_counter.hpp"
#include "kiip/io/c3d.hpp"

namespace {

using kiip::io::C3dReadOptions;
using kiip::io::parseC3d;
using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------------------------------
// The test's own C3D byte writer.

struct Writer {
  int proc = 84;  // 84 Intel, 85 DEC, 86 MIPS
  Bytes b;

  void u8(int v) { b.push_back(static_cast<std::uint8_t>(v & 0xFF)); }
  void u16(int v) {
    const auto w = static_cast<std::uint16_t>(v & 0xFFFF);
    if (proc == 86) {
      u8(w >> 8);
      u8(w);
    } else {
      u8(w);
      u8(w >> 8);
    }
  }
  void f32(float v) {
    if (proc == 85) {
      // VAX F-float: the IEEE single of 4v (the DEC exponent bias is 2 larger), with its
      // two 16-bit halves swapped, each half little-endian.
      const std::uint32_t bits = v == 0.0f ? 0u : std::bit_cast<std::uint32_t>(v * 4.0f);
      u8(static_cast<int>(bits >> 16));
      u8(static_cast<int>(bits >> 24));
      u8(static_cast<int>(bits));
      u8(static_cast<int>(bits >> 8));
      return;
    }
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
    if (proc == 86) {
      for (int s = 24; s >= 0; s -= 8) u8(static_cast<int>(bits >> s));
    } else {
      for (int s = 0; s < 32; s += 8) u8(static_cast<int>(bits >> s));
    }
  }
  void text(const std::string& s) {
    for (char c : s) u8(c);
  }
  void pad() {
    while (b.size() % 512 != 0) u8(0);
  }
};

struct Param {
  int group;  // positive: parameter of that group; negative: the group itself
  std::string name;
  int type = 0;  // -1, 1, 2, 4
  std::vector<int> dims;
  Bytes data;  // already encoded
  std::string description;
  bool locked = false;
};

struct Sample {
  double x = 0, y = 0, z = 0;
  int residual = 0;  // negative: invalid
};

struct Spec {
  int proc = 84;
  bool is_float = true;
  float scale = -0.1f;
  float rate = 100.0f;
  std::vector<std::string> labels{"A", "B", "C"};
  std::size_t frames = 4;
  int first = 1;
  std::size_t analog_channels = 0;
  std::size_t analog_per_frame = 0;  // samples per channel per frame
  std::string units = "mm";
  std::string x_screen = "+X", y_screen = "+Z";
  bool trial = false;
  std::uint32_t trial_start = 0, trial_end = 0;
  int header_last_override = -1;
  std::size_t gap_blocks = 0;  // empty blocks between parameters and data
  int param_block = 2;
  std::vector<Param> extra;  // appended parameters
  std::function<Sample(std::size_t, std::size_t)> sample = [](std::size_t f, std::size_t m) {
    return Sample{10.0 * static_cast<double>(m) + 1.0, static_cast<double>(f) + 0.5, -2.25, 0};
  };
};

Bytes encodeWith(int proc, const std::function<void(Writer&)>& f) {
  Writer w;
  w.proc = proc;
  f(w);
  return w.b;
}

Param charParam(int group, const std::string& name, const std::vector<std::string>& values, std::size_t length) {
  Param p{group, name, -1, {static_cast<int>(length), static_cast<int>(values.size())}, {}, "", false};
  for (const auto& v : values) {
    std::string s = v;
    s.resize(length, ' ');
    for (char c : s) p.data.push_back(static_cast<std::uint8_t>(c));
  }
  return p;
}
Param textParam(int group, const std::string& name, const std::string& value) {
  Param p{group, name, -1, {static_cast<int>(value.size())}, {}, "", false};
  for (char c : value) p.data.push_back(static_cast<std::uint8_t>(c));
  return p;
}
Param intParam(int proc, int group, const std::string& name, std::vector<int> values, bool array = false) {
  Param p{group, name, 2, {}, {}, "", false};
  if (array || values.size() != 1) p.dims = {static_cast<int>(values.size())};
  p.data = encodeWith(proc, [&](Writer& w) {
    for (int v : values) w.u16(v);
  });
  return p;
}
Param floatParam(int proc, int group, const std::string& name, float v) {
  Param p{group, name, 4, {}, {}, "", false};
  p.data = encodeWith(proc, [&](Writer& w) { w.f32(v); });
  return p;
}

/// Writes the parameter records with correct next offsets (the last one's is 0).
void writeParams(Writer& w, const std::vector<Param>& params) {
  for (std::size_t i = 0; i < params.size(); ++i) {
    const Param& p = params[i];
    const int n = static_cast<int>(p.name.size());
    w.u8(p.locked ? -n : n);
    w.u8(p.group);
    w.text(p.name);
    const std::size_t rest =
        p.group < 0 ? 2 + 1 + p.description.size() : 2 + 2 + p.dims.size() + p.data.size() + 1 + p.description.size();
    w.u16(i + 1 == params.size() ? 0 : static_cast<int>(rest));
    if (p.group > 0) {
      w.u8(p.type);
      w.u8(static_cast<int>(p.dims.size()));
      for (int d : p.dims) w.u8(d);
      w.b.insert(w.b.end(), p.data.begin(), p.data.end());
    }
    w.u8(static_cast<int>(p.description.size()));
    w.text(p.description);
  }
}

/// The expected decoded value of a sample: int16 files store round(v / scale).
double storedValue(const Spec& s, double v) {
  if (s.is_float) return static_cast<double>(static_cast<float>(v));
  return static_cast<double>(static_cast<std::int16_t>(std::lround(v / static_cast<double>(s.scale)))) *
         static_cast<double>(s.scale);
}

Bytes build(const Spec& s) {
  const int pr = s.proc;
  std::vector<Param> params;
  params.push_back({-1, "POINT", 0, {}, {}, "3-D point parameters", false});
  params.push_back({-2, "ANALOG", 0, {}, {}, "", true});
  params.push_back(intParam(pr, 1, "USED", {static_cast<int>(s.labels.size())}));
  params.push_back(floatParam(pr, 1, "SCALE", s.scale));
  params.push_back(floatParam(pr, 1, "RATE", s.rate));
  params.push_back(intParam(pr, 1, "FRAMES", {static_cast<int>(std::min<std::size_t>(s.frames, 65535))}));
  std::size_t length = 1;
  for (const auto& l : s.labels) length = std::max(length, l.size());
  for (std::size_t at = 0, k = 1; at < s.labels.size() || at == 0; at += 255, ++k) {
    const std::vector<std::string> chunk(s.labels.begin() + static_cast<std::ptrdiff_t>(at),
                                         s.labels.begin() + static_cast<std::ptrdiff_t>(std::min(s.labels.size(), at + 255)));
    params.push_back(charParam(1, k == 1 ? std::string("LABELS") : std::string("LABELS").append(std::to_string(k)), chunk, length));
    if (s.labels.empty()) break;
  }
  if (!s.units.empty()) params.push_back(textParam(1, "UNITS", s.units));
  params.push_back(textParam(1, "X_SCREEN", s.x_screen));
  params.push_back(textParam(1, "Y_SCREEN", s.y_screen));
  params.push_back(intParam(pr, 2, "USED", {static_cast<int>(s.analog_channels)}));
  params.push_back(floatParam(pr, 2, "RATE", s.rate * static_cast<float>(s.analog_per_frame)));
  if (s.trial) {
    params.push_back({-3, "TRIAL", 0, {}, {}, "", false});
    params.push_back(intParam(pr, 3, "ACTUAL_START_FIELD",
                              {static_cast<int>(s.trial_start & 0xFFFF), static_cast<int>(s.trial_start >> 16)}));
    params.push_back(intParam(pr, 3, "ACTUAL_END_FIELD",
                              {static_cast<int>(s.trial_end & 0xFFFF), static_cast<int>(s.trial_end >> 16)}));
  }
  for (const auto& p : s.extra) params.push_back(p);

  Writer pw;
  pw.proc = pr;
  writeParams(pw, params);
  const std::size_t param_blocks = (4 + pw.b.size() + 511) / 512;
  const std::size_t data_block = static_cast<std::size_t>(s.param_block) + param_blocks + s.gap_blocks;

  Writer w;
  w.proc = pr;
  const std::size_t analog_words = s.analog_channels * s.analog_per_frame;
  const int last = s.header_last_override >= 0 ? s.header_last_override
                   : s.frames == 0           ? s.first - 1
                                             : static_cast<int>(std::min<std::size_t>(
                                                   static_cast<std::size_t>(s.first) + s.frames - 1, 65535));
  w.u8(s.param_block);
  w.u8(0x50);
  w.u16(static_cast<int>(s.labels.size()));
  w.u16(static_cast<int>(analog_words));
  w.u16(s.first);
  w.u16(last);
  w.u16(7);  // max interpolation gap
  w.f32(s.scale);
  w.u16(static_cast<int>(data_block));
  w.u16(static_cast<int>(s.analog_per_frame));
  w.f32(s.rate);
  w.pad();
  while (w.b.size() < static_cast<std::size_t>(s.param_block - 1) * 512) w.u8(0xFF);
  w.u8(1);
  w.u8(0x50);
  w.u8(static_cast<int>(param_blocks));
  w.u8(pr);
  w.b.insert(w.b.end(), pw.b.begin(), pw.b.end());
  w.pad();
  for (std::size_t g = 0; g < s.gap_blocks * 512; ++g) w.u8(0xFF);
  for (std::size_t f = 0; f < s.frames; ++f) {
    for (std::size_t m = 0; m < s.labels.size(); ++m) {
      const Sample p = s.sample(f, m);
      if (s.is_float) {
        w.f32(static_cast<float>(p.x));
        w.f32(static_cast<float>(p.y));
        w.f32(static_cast<float>(p.z));
        w.f32(static_cast<float>(p.residual));
      } else {
        for (double v : {p.x, p.y, p.z}) w.u16(static_cast<int>(std::lround(v / static_cast<double>(s.scale))));
        w.u16(p.residual);
      }
    }
    // Analog samples: values that would be nonsense as points, to show they are skipped.
    for (std::size_t a = 0; a < analog_words; ++a) {
      if (s.is_float) {
        w.f32(-12345.0f - static_cast<float>(a));
      } else {
        w.u16(-4321 - static_cast<int>(a));
      }
    }
  }
  return w.b;
}

/// Checks every sample of `file` against the spec's generator.
void checkAgainstSpec(const kiip::io::C3dFile& file, const Spec& s, bool keep_zero = false) {
  const auto& t = file.trajectories;
  BOOST_TEST_REQUIRE(t.frameCount() == s.frames);
  BOOST_TEST_REQUIRE(t.markerCount() == s.labels.size());
  for (std::size_t f = 0; f < s.frames; ++f)
    for (std::size_t m = 0; m < s.labels.size(); ++m) {
      const Sample p = s.sample(f, m);
      const double x = storedValue(s, p.x), y = storedValue(s, p.y), z = storedValue(s, p.z);
      const bool zero = x == 0.0 && y == 0.0 && z == 0.0;
      const bool expect_valid = p.residual >= 0 && (keep_zero || !zero);
      BOOST_TEST_REQUIRE(t.valid(f, m) == expect_valid, "frame " << f << " marker " << m);
      if (expect_valid) {
        const kiip::Vec3d q = t.point(f, m);
        BOOST_TEST_REQUIRE(q.x() == x);
        BOOST_TEST_REQUIRE(q.y() == y);
        BOOST_TEST_REQUIRE(q.z() == z);
      }
    }
}

Bytes readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (std::string("kiip_io_c3d_").append(std::to_string(::getpid())).append("_").append(name)))
      .string();
}

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const kiip::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// ---------------------------------------------------------------------------------------

BOOST_AUTO_TEST_SUITE(io_c3d)

BOOST_AUTO_TEST_CASE(dec_float_conversion_matches_the_vax_definition) {
  // VAX F: value = 0.1f x 2^(e-128). 1.0 = 0.5 x 2^1: e = 129, fraction 0 -> word 0x4080.
  const std::uint8_t one[4] = {0x80, 0x40, 0x00, 0x00};
  BOOST_TEST(kiip::io::detail::decodeDecFloat(one) == 1.0);
  // -2.5 = -0.625 x 2^2: e = 130, 0.625 = 0.5 + 0.125 -> fraction bit 21 -> 0xC120 0x0000.
  const std::uint8_t m25[4] = {0x20, 0xC1, 0x00, 0x00};
  BOOST_TEST(kiip::io::detail::decodeDecFloat(m25) == -2.5);
  // Low word carries the low fraction bits: 1 + 2^-23 -> 0x4080 0x0001.
  const std::uint8_t eps[4] = {0x80, 0x40, 0x01, 0x00};
  BOOST_TEST(kiip::io::detail::decodeDecFloat(eps) == 1.0 + std::ldexp(1.0, -23));
  const std::uint8_t zero[4] = {0, 0, 0, 0};
  BOOST_TEST(kiip::io::detail::decodeDecFloat(zero) == 0.0);
  const std::uint8_t reserved[4] = {0x00, 0x80, 0x00, 0x00};
  BOOST_TEST(std::isnan(kiip::io::detail::decodeDecFloat(reserved)));
  // Smallest DEC exponent: 0.5 x 2^-127 = 2^-128, an IEEE single subnormal; exact in double.
  const std::uint8_t tiny[4] = {0x80, 0x00, 0x00, 0x00};
  BOOST_TEST(kiip::io::detail::decodeDecFloat(tiny) == std::ldexp(1.0, -128));
}

BOOST_AUTO_TEST_CASE(every_processor_and_point_format) {
  for (int proc : {84, 85, 86})
    for (bool is_float : {true, false}) {
      BOOST_TEST_CONTEXT("proc " << proc << (is_float ? " float" : " int")) {
        Spec s;
        s.proc = proc;
        s.is_float = is_float;
        s.scale = is_float ? -0.25f : 0.125f;
        s.rate = 120.0f;
        s.frames = 6;
        s.first = 17;
        s.labels = {"LASI", "RASI", "SACR", "LKNE"};
        s.analog_channels = 3;
        s.analog_per_frame = 4;
        s.sample = [](std::size_t f, std::size_t m) {
          Sample p{100.0 * static_cast<double>(m) - 37.5, 0.125 * static_cast<double>(f) + 3.0, -1000.0 + static_cast<double>(f * m), 3};
          if (m == 2) p = {0, 0, 0, 0};                  // SACR: all zero, residual ok
          if (m == 3 && f % 2 == 1) p.residual = -1;     // LKNE: invalid every other frame
          return p;
        };
        const Bytes bytes = build(s);
        const auto file = parseC3d(bytes, {}, "synthetic.c3d");
        const char* names[] = {"Intel", "DEC", "MIPS"};
        BOOST_TEST(file.info.processor == names[proc - 84]);
        BOOST_TEST(file.info.isFloat == is_float);
        BOOST_TEST(file.info.scale == static_cast<double>(s.scale));
        BOOST_TEST(file.info.rate == 120.0);
        BOOST_TEST(file.info.points == 4u);
        BOOST_TEST(file.info.frames == 6u);
        BOOST_TEST(file.info.firstFrame == 17);
        BOOST_TEST(file.info.lastFrame == 22);
        BOOST_TEST(file.info.units == "mm");
        BOOST_TEST(file.info.xScreen == "+X");
        BOOST_TEST(file.info.yScreen == "+Z");
        BOOST_TEST(file.info.analogChannels == 3u);
        BOOST_TEST(file.info.analogSamplesPerFrame == 12u);
        BOOST_TEST(file.info.analogRate == 480.0);
        BOOST_TEST(file.info.maxInterpolationGap == 7u);
        BOOST_TEST(file.info.labels == s.labels, boost::test_tools::per_element());
        BOOST_TEST(file.trajectories.rate == 120.0);
        BOOST_TEST(file.trajectories.firstFrame == 17);
        BOOST_TEST(file.trajectories.units == "mm");
        checkAgainstSpec(file, s);
        // SACR is missing by default and kept, at the origin, with the option.
        BOOST_TEST(!file.trajectories.valid(0, 2));
        const auto kept = parseC3d(bytes, C3dReadOptions{.keepZeroPoints = true});
        checkAgainstSpec(kept, s, true);
        BOOST_TEST(kept.trajectories.valid(0, 2));
        BOOST_TEST(kept.trajectories.point(0, 2).norm() == 0.0);
        // The metadata survive decoding of the parameter section.
        const auto* used = file.parameter("point", "used");
        BOOST_TEST_REQUIRE(used != nullptr);
        BOOST_TEST(used->number().value() == 4.0);
        BOOST_TEST(file.parameters.findGroup("POINT")->description == "3-D point parameters");
        BOOST_TEST(file.parameters.findGroup("ANALOG")->locked);
        BOOST_TEST(!file.parameters.findGroup("POINT")->locked);
      }
    }
}

BOOST_AUTO_TEST_CASE(moved_sections_and_extra_blocks_are_honoured) {
  Spec s;
  s.param_block = 4;  // two junk blocks before the parameters
  s.gap_blocks = 3;   // and three after them
  const auto file = parseC3d(build(s));
  BOOST_TEST(file.info.parameterBlock == 4u);
  checkAgainstSpec(file, s);
}

BOOST_AUTO_TEST_CASE(parameters_of_every_type_dimension_and_flag) {
  Spec s;
  s.proc = 86;
  Param bytes{1, "BYTES", 1, {2, 3}, {1, 2, 3, 4, 5, 250}, "six bytes", true};
  Param floats{1, "MATRIX", 4, {2, 2}, {}, "", false};
  floats.data = encodeWith(86, [](Writer& w) {
    for (float v : {1.5f, -2.0f, 0.0f, 1e-3f}) w.f32(v);
  });
  Param empty{1, "EMPTY", 2, {3, 0}, {}, "", false};
  Param cube = charParam(1, "NAMES3D", {"ab", "cd", "ef", "gh"}, 2);
  cube.dims = {2, 2, 2};
  s.extra = {bytes, floats, empty, cube};
  const auto file = parseC3d(build(s));
  const auto* b = file.parameter("POINT", "BYTES");
  BOOST_TEST_REQUIRE(b != nullptr);
  BOOST_TEST((b->type == kiip::io::C3dType::Byte));
  BOOST_TEST(b->locked);
  BOOST_TEST(b->description == "six bytes");
  BOOST_TEST((b->dimensions == std::vector<int>{2, 3}));
  BOOST_TEST(b->size() == 6u);
  BOOST_TEST(b->number(5).value() == 250.0);
  const auto* m = file.parameter("POINT", "MATRIX");
  BOOST_TEST_REQUIRE(m != nullptr);
  BOOST_TEST((m->floats == std::vector<float>{1.5f, -2.0f, 0.0f, 1e-3f}));
  const auto* e = file.parameter("POINT", "EMPTY");
  BOOST_TEST_REQUIRE(e != nullptr);
  BOOST_TEST(e->size() == 0u);
  const auto* c = file.parameter("POINT", "NAMES3D");
  BOOST_TEST_REQUIRE(c != nullptr);
  BOOST_TEST((c->strings() == std::vector<std::string>{"ab", "cd", "ef", "gh"}));
  BOOST_TEST(file.parameter("POINT", "NOPE") == nullptr);
}

BOOST_AUTO_TEST_CASE(units_array_takes_the_first_non_empty_entry) {
  Spec s;
  s.units.clear();
  s.extra = {charParam(1, "UNITS", {"", "m", "mm"}, 4)};
  const auto file = parseC3d(build(s));
  BOOST_TEST(file.info.units == "m");
  BOOST_TEST(file.trajectories.metresPerUnit() == 1.0);
}

BOOST_AUTO_TEST_CASE(labels_continue_in_labels2_and_missing_ones_are_named) {
  Spec s;
  s.labels.clear();
  for (int i = 0; i < 300; ++i) s.labels.push_back(std::string("M").append(std::to_string(i)));
  s.frames = 2;
  const auto file = parseC3d(build(s));
  BOOST_TEST(file.info.labels == s.labels, boost::test_tools::per_element());
  checkAgainstSpec(file, s);
  // Fewer labels than points: the rest are named by index.
  Spec t;
  t.labels = {"A", "", "C"};
  const auto named = parseC3d(build(t));
  BOOST_TEST(named.info.labels[1] == "*1");
}

BOOST_AUTO_TEST_CASE(more_than_65535_frames_via_trial_fields) {
  Spec s;
  s.labels = {"P"};
  s.frames = 70000;
  s.first = 1;
  s.trial = true;
  s.trial_start = 1;
  s.trial_end = 70000;
  s.sample = [](std::size_t f, std::size_t) {
    return Sample{static_cast<double>(f), 1.0, 2.0, 0};  // f = 0 -> (0, 1, 2): not all zero
  };
  const auto file = parseC3d(build(s));
  BOOST_TEST(file.info.frames == 70000u);
  BOOST_TEST(file.info.lastFrame == 70000);
  BOOST_TEST(file.trajectories.frameCount() == 70000u);
  BOOST_TEST(file.trajectories.point(69999, 0).x() == 69999.0);
  BOOST_TEST(file.trajectories.point(65536, 0).x() == 65536.0);

  // A start past 65535 too: the header holds the low words.
  Spec late = s;
  late.frames = 3;
  late.trial_start = 100000;
  late.trial_end = 100002;
  late.first = 100000 & 0xFFFF;
  late.header_last_override = 100002 & 0xFFFF;
  const auto f2 = parseC3d(build(late));
  BOOST_TEST(f2.info.firstFrame == 100000);
  BOOST_TEST(f2.info.frames == 3u);

  // TRIAL fields that disagree with the header (a decimated file) lose to it.
  Spec stale = s;
  stale.frames = 5;
  stale.trial_end = 50;
  const auto f3 = parseC3d(build(stale));
  BOOST_TEST(f3.info.frames == 5u);
  BOOST_TEST(!f3.info.warnings.empty());
}

BOOST_AUTO_TEST_CASE(zero_points) {
  Spec s;
  s.labels.clear();
  s.frames = 10;
  s.analog_channels = 2;
  s.analog_per_frame = 1;
  const auto file = parseC3d(build(s));
  BOOST_TEST(file.info.points == 0u);
  BOOST_TEST(file.info.frames == 10u);
  BOOST_TEST(file.trajectories.frameCount() == 0u);
  BOOST_TEST(file.trajectories.xyz.empty());
}

BOOST_AUTO_TEST_CASE(round_trip_is_exact) {
  kiip::io::MarkerTrajectories t;
  t.rate = 239.75;
  t.firstFrame = 42;
  t.units = "m";
  for (int i = 0; i < 300; ++i) t.labels.push_back(std::string("Subject:Marker_").append(std::to_string(i)));
  t.resize(7);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3000.0f, 3000.0f);
  for (std::size_t f = 0; f < 7; ++f)
    for (std::size_t m = 0; m < t.labels.size(); ++m)
      if ((f * 31 + m) % 11 != 0) t.setPoint(f, m, kiip::Vec3d(u(rng), u(rng), u(rng)));
  const Bytes bytes = kiip::io::encodeC3d(t);
  const auto back = parseC3d(bytes);
  BOOST_TEST(back.trajectories.labels == t.labels, boost::test_tools::per_element());
  BOOST_TEST(back.trajectories.rate == t.rate);
  BOOST_TEST(back.trajectories.firstFrame == 42);
  BOOST_TEST(back.trajectories.units == "m");
  BOOST_TEST(back.info.processor == "Intel");
  BOOST_TEST(back.info.isFloat);
  BOOST_TEST(back.info.warnings.empty());
  BOOST_TEST(back.parameter("POINT", "LABELS2") != nullptr);
  BOOST_TEST(back.parameter("POINT", "DESCRIPTIONS2") != nullptr);
  BOOST_TEST_REQUIRE(back.trajectories.xyz.size() == t.xyz.size());
  for (std::size_t i = 0; i < t.xyz.size(); ++i) {
    if (std::isnan(t.xyz[i])) {
      BOOST_TEST_REQUIRE(std::isnan(back.trajectories.xyz[i]));
    } else {
      BOOST_TEST_REQUIRE(std::bit_cast<std::uint64_t>(back.trajectories.xyz[i]) == std::bit_cast<std::uint64_t>(t.xyz[i]));
    }
  }
  // Written missing samples carry residual -1, so they stay missing even with keepZeroPoints.
  const auto kept = parseC3d(bytes, C3dReadOptions{.keepZeroPoints = true});
  BOOST_TEST(!kept.trajectories.valid(0, 0));

  // Through a file as well.
  const std::string path = tempPath("round_trip.c3d");
  kiip::io::writeC3d(path, t);
  BOOST_TEST((readAll(path) == bytes));
  const auto from_file = kiip::io::readC3d(path);
  BOOST_TEST(from_file.trajectories.labels == t.labels, boost::test_tools::per_element());
  std::filesystem::remove(path);
}

BOOST_AUTO_TEST_CASE(round_trip_past_65535_frames) {
  kiip::io::MarkerTrajectories t;
  t.rate = 1000.0;
  t.firstFrame = 5;
  t.labels = {"only"};
  t.resize(70000);
  for (std::size_t f = 0; f < 70000; ++f) t.setPoint(f, 0, kiip::Vec3d(static_cast<double>(f), -1.0, 0.5));
  const auto back = parseC3d(kiip::io::encodeC3d(t));
  BOOST_TEST(back.info.frames == 70000u);
  BOOST_TEST(back.info.firstFrame == 5);
  BOOST_TEST(back.info.lastFrame == 70004);
  BOOST_TEST(back.parameter("TRIAL", "ACTUAL_END_FIELD") != nullptr);
  BOOST_TEST(back.trajectories.point(69999, 0).x() == 69999.0);
}

BOOST_AUTO_TEST_CASE(writer_rejects_what_c3d_cannot_hold) {
  kiip::io::MarkerTrajectories t;
  t.labels = {"a"};
  t.resize(1);
  BOOST_CHECK_THROW(kiip::io::encodeC3d(t), kiip::Error);  // rate 0
  t.rate = 100;
  t.labels = {std::string(256, 'x')};
  t.resize(1);
  BOOST_CHECK_THROW(kiip::io::encodeC3d(t), kiip::Error);
  t.labels = {"a"};
  t.firstFrame = -1;
  BOOST_CHECK_THROW(kiip::io::encodeC3d(t), kiip::Error);
}

BOOST_AUTO_TEST_CASE(stream_reader_matches_the_whole_file_reader_and_does_not_allocate) {
  Spec s;
  s.proc = 85;
  s.is_float = false;
  s.scale = 0.5f;
  s.frames = 9;
  s.first = 3;
  s.analog_channels = 2;
  s.analog_per_frame = 5;
  s.sample = [](std::size_t f, std::size_t m) {
    return Sample{static_cast<double>(f) * 2.0, static_cast<double>(m) * -4.0, 8.0, (f + m) % 4 == 0 ? -1 : 0};
  };
  const Bytes bytes = build(s);
  const std::string path = tempPath("stream.c3d");
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  const auto whole = parseC3d(bytes);
  kiip::io::C3dStreamReader reader(path);
  BOOST_TEST(reader.info().processor == "DEC");
  BOOST_TEST(reader.info().frames == 9u);
  std::vector<kiip::Vec3d> pos(3);
  bool valid[3];
  std::size_t frames = 0;
  long long allocations = 0;
  while (true) {
    const kiip::test::AllocationCounter counter;
    const bool more = reader.next(pos, valid);
    allocations += counter.count();
    if (!more) break;
    for (std::size_t m = 0; m < 3; ++m) {
      BOOST_TEST_REQUIRE(valid[m] == whole.trajectories.valid(frames, m));
      if (valid[m]) BOOST_TEST_REQUIRE((pos[m] == whole.trajectories.point(frames, m)));
      else BOOST_TEST_REQUIRE(std::isnan(pos[m].x()));
    }
    ++frames;
    BOOST_TEST(reader.frameIndex() == frames);
  }
  BOOST_TEST(frames == 9u);
  BOOST_TEST(allocations == 0);
  std::vector<kiip::Vec3d> wrong(2);
  BOOST_CHECK_THROW(kiip::io::C3dStreamReader(path).next(wrong, std::span<bool>(valid, 2)), kiip::Error);

  // A file cut inside its data: the stream reader fails at construction like readC3d.
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size() - 10));
  }
  BOOST_CHECK_THROW(kiip::io::C3dStreamReader{path}, kiip::Error);
  BOOST_CHECK_THROW(kiip::io::readC3d(path), kiip::Error);
  // ... and with allowTruncatedData both read the complete frames.
  const C3dReadOptions lenient{.allowTruncatedData = true};
  BOOST_TEST(kiip::io::readC3d(path, lenient).info.frames == 8u);
  BOOST_TEST(kiip::io::C3dStreamReader(path, lenient).info().frames == 8u);
  std::filesystem::remove(path);
  BOOST_CHECK_THROW(kiip::io::C3dStreamReader(tempPath("does_not_exist.c3d")), kiip::Error);
}

// ---------------------------------------------------------------------------------------
// Hostile input: each fault gives a kiip::Error whose message names it.

// The readers decode a frame at a time with one loop per format (decodeC3dFrame); it must
// agree bit for bit with the point-by-point rule (decodeC3dPoint) on any bytes at all:
// random words, and words chosen to hit the edges (NaN, infinities, zero, residual
// signs, 32768 and 65535 as float residuals, subnormals, DEC reserved operands).
BOOST_AUTO_TEST_CASE(frame_decoder_agrees_with_the_point_decoder_on_any_bytes) {
  using kiip::io::C3dProcessor;
  using kiip::io::detail::C3dFrameFormat;
  std::mt19937 rng(13);
  const std::uint32_t edges[] = {0x00000000u, 0x80000000u, 0x7F800000u, 0xFF800000u, 0x7FC00000u,
                                 0x00000001u, 0x3F800000u, 0xBF800000u, 0x47000000u, 0x477FFF00u,
                                 0x46FFFE00u, 0x00008000u, 0x0000FFFFu, 0x00800000u};
  for (const C3dProcessor proc : {C3dProcessor::Intel, C3dProcessor::Dec, C3dProcessor::Mips})
    for (const bool is_float : {true, false})
      for (const bool keep_zero : {false, true}) {
        BOOST_TEST_CONTEXT(kiip::io::c3dProcessorName(proc) << (is_float ? " float" : " int")
                                                            << (keep_zero ? " keep-zero" : "")) {
          C3dFrameFormat fmt;
          fmt.processor = proc;
          fmt.is_float = is_float;
          fmt.scale = 0.37;
          fmt.points = 257;
          fmt.keep_zero_points = keep_zero;
          for (int round = 0; round < 40; ++round) {
            std::vector<std::uint8_t> frame(fmt.frameBytes());
            for (std::size_t w = 0; w + 4 <= frame.size(); w += 4) {
              std::uint32_t v = static_cast<std::uint32_t>(rng());
              const std::uint32_t pick = rng() % 4;
              if (pick == 0) v = edges[rng() % std::size(edges)];
              if (pick == 1) v = 0;  // all-zero points happen often in real files
              if (rng() % 2 == 0) v = (v >> 24) | ((v >> 8) & 0xFF00u) | ((v << 8) & 0xFF0000u) | (v << 24);
              std::memcpy(frame.data() + w, &v, 4);
            }
            std::vector<double> whole(fmt.points * 3, 1.0);
            const std::size_t valid = kiip::io::detail::decodeC3dFrame(fmt, frame.data(), whole.data());
            // The validity-only decoder (kiip info's) by the same rules.
            const std::unique_ptr<bool[]> present = std::make_unique<bool[]>(fmt.points);
            BOOST_TEST_REQUIRE(kiip::io::detail::decodeC3dValidity(fmt, frame.data(), present.get()) == valid);
            std::size_t expected_valid = 0;
            for (std::size_t i = 0; i < fmt.points; ++i) {
              double xyz[3] = {2.0, 2.0, 2.0};
              const bool ok = kiip::io::detail::decodeC3dPoint(fmt, frame.data(), i, xyz);
              expected_valid += ok ? 1 : 0;
              for (int a = 0; a < 3; ++a) {
                const double got = whole[3 * i + static_cast<std::size_t>(a)];
                BOOST_TEST_REQUIRE((std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(xyz[a]) ||
                                    (std::isnan(got) && std::isnan(xyz[a]))));
              }
              BOOST_TEST_REQUIRE(ok == !std::isnan(whole[3 * i]));
              BOOST_TEST_REQUIRE(present[i] == ok);
            }
            BOOST_TEST_REQUIRE(valid == expected_valid);
          }
        }
      }
}

// The stream reader's flat next() reads the file in blocks of many frames; across block
// ends, after seekFrame (backwards and forwards) and at the end it must give what the
// whole-file reader gives, without allocating.
BOOST_AUTO_TEST_CASE(stream_reader_blocks_and_seeks_match_the_whole_file_reader) {
  Spec s;
  s.labels.clear();
  for (int m = 0; m < 300; ++m) {
    std::string label(1, 'M');
    label += std::to_string(m);
    s.labels.push_back(label);
  }
  s.frames = 2000;  // 300 points x 16 bytes: 54 frames per 256 KiB block, 38 blocks
  s.analog_channels = 1;
  s.analog_per_frame = 2;
  s.sample = [](std::size_t f, std::size_t m) {
    return Sample{static_cast<double>(f) + 0.25, static_cast<double>(m), 1.5, (f * 7 + m) % 11 == 0 ? -1 : 0};
  };
  const Bytes bytes = build(s);
  const std::string path = tempPath("stream_blocks.c3d");
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  const auto whole = parseC3d(bytes);
  const std::vector<double>& ref = whole.trajectories.xyz;
  kiip::io::C3dStreamReader reader(path);
  const std::size_t n = reader.info().points * 3;
  std::vector<double> xyz(n);
  const auto same_as = [&](std::size_t f) {
    for (std::size_t i = 0; i < n; ++i) {
      const double r = ref[f * n + i];
      if (!(xyz[i] == r || (std::isnan(xyz[i]) && std::isnan(r)))) return false;
    }
    return true;
  };
  long long allocations = 0;
  std::size_t f = 0;
  for (;; ++f) {
    const kiip::test::AllocationCounter counter;
    const bool more = reader.next(std::span<double>(xyz));
    allocations += counter.count();
    if (!more) break;
    BOOST_TEST_REQUIRE(same_as(f));
  }
  BOOST_TEST(f == 2000u);
  for (const std::size_t at : {1999u, 0u, 53u, 54u, 1000u, 1u, 1080u}) {
    const kiip::test::AllocationCounter counter;
    reader.seekFrame(at);
    const bool more = reader.next(std::span<double>(xyz));
    allocations += counter.count();
    BOOST_TEST_REQUIRE(more);
    BOOST_TEST_REQUIRE(same_as(at));
    BOOST_TEST(reader.frameIndex() == at + 1);
  }
  BOOST_TEST(allocations == 0);
  // nextValid: which points are present, frame by frame, as next() has them.
  {
    kiip::io::C3dStreamReader gaps(path);
    const std::size_t points = gaps.info().points;
    const std::unique_ptr<bool[]> present = std::make_unique<bool[]>(points);
    std::size_t g = 0;
    for (;; ++g) {
      const kiip::test::AllocationCounter counter;
      const bool more = gaps.nextValid(std::span<bool>(present.get(), points));
      allocations += counter.count();
      if (!more) break;
      for (std::size_t m = 0; m < points; ++m)
        BOOST_TEST_REQUIRE(present[m] == !std::isnan(ref[g * n + 3 * m]));
    }
    BOOST_TEST(g == 2000u);
    BOOST_TEST(allocations == 0);
    BOOST_CHECK_THROW(kiip::io::C3dStreamReader(path).nextValid(std::span<bool>(present.get(), points - 1)),
                      kiip::Error);
  }
  reader.seekFrame(2000);
  BOOST_TEST(!reader.next(std::span<double>(xyz)));
  BOOST_CHECK_THROW(reader.seekFrame(2001), kiip::Error);
  std::vector<double> wrong(n - 1);
  reader.seekFrame(0);
  BOOST_CHECK_THROW(reader.next(std::span<double>(wrong)), kiip::Error);
  std::filesystem::remove(path);
}

BOOST_AUTO_TEST_CASE(hostile_inputs_fail_with_clear_messages) {
  Spec s;
  const Bytes good = build(s);
  const auto expect = [](const Bytes& b, const std::string& fragment) {
    const std::string message = errorOf([&] { (void)parseC3d(b, {}, "bad.c3d"); });
    BOOST_TEST(message.find(fragment) != std::string::npos, "'" << message << "' lacks '" << fragment << "'");
    BOOST_TEST(message.rfind("bad.c3d: ", 0) == 0u, message);
  };
  expect({}, "empty file");
  expect(Bytes(good.begin(), good.begin() + 100), "truncated header");
  Bytes b = good;
  b[1] = 0x51;
  expect(b, "not a C3D file");
  b = good;
  b[512 + 3] = 83;
  expect(b, "unknown processor type 83");
  b = good;
  b[512 + 3] = 87;
  expect(b, "unknown processor type 87");
  b = good;
  b[0] = 200;
  expect(b, "past the end of the file");
  b = good;
  b[0] = 1;
  expect(b, "points into the header");
  b = good;
  b[16] = 0xFF;  // data pointer past the end, and POINT:DATA_START absent
  b[17] = 0x7F;
  expect(b, "3D data pointer");
  b = good;
  b[2] = 0xFF;  // 65535 points in a small file
  b[3] = 0xFF;
  expect(b, "truncated 3D data");
  expect(Bytes(good.begin(), good.end() - 1), "truncated 3D data");
  // The POINT group record's next offset pointed far past the section.
  b = good;
  b[512 + 4 + 2 + 5] = 0x00;
  b[512 + 4 + 2 + 5 + 1] = 0x7F;
  expect(b, "points past the parameter section");
  // Cut inside the parameter section.
  expect(Bytes(good.begin(), good.begin() + 512 + 40), "truncated");

  // A parameter whose dimensions claim more than the section holds.
  Spec big = s;
  big.extra = {Param{1, "HUGE", 4, {255, 255, 255}, {}, "", false}};
  expect(build(big), "extends past the parameter section");
  Spec type = s;
  type.extra = {Param{1, "ODD", 3, {}, {0, 0, 0}, "", false}};
  expect(build(type), "unknown type 3");
  Spec dup = s;
  dup.extra = {Param{-1, "AGAIN", 0, {}, {}, "", false}};
  expect(build(dup), "duplicate group id 1");
  Spec dup_name = s;
  dup_name.extra = {Param{-5, "POINT", 0, {}, {}, "", false}, intParam(84, 5, "X", {1})};
  expect(build(dup_name), "duplicate group 'POINT'");
  Spec dup_param = s;
  dup_param.extra = {floatParam(84, 1, "RATE", 50.0f)};
  expect(build(dup_param), "duplicate parameter POINT:RATE");
  Spec zero_scale = s;
  zero_scale.scale = 0.0f;
  zero_scale.extra = {};
  // POINT:SCALE (also 0 here) cannot stand in.
  expect(build(zero_scale), "no usable point scale");
}

BOOST_AUTO_TEST_CASE(tolerated_faults_load_with_warnings) {
  // An empty group sharing a name with a full one (Vicon Nexus), and a repeated
  // identical parameter outside POINT/ANALOG/TRIAL (Nexus PROCESSING): both load.
  Spec s;
  s.extra = {Param{-5, "PROCESSING", 0, {}, {}, "", false}, Param{-6, "PROCESSING", 0, {}, {}, "", false},
             floatParam(84, 5, "Mass", 74.0f), floatParam(84, 5, "Mass", 74.0f)};
  const auto file = parseC3d(build(s));
  BOOST_TEST(file.parameter("PROCESSING", "MASS")->floats[0] == 74.0f);
  BOOST_TEST(file.info.warnings.size() == 2u);
  checkAgainstSpec(file, s);
  // A header without a data pointer: POINT:DATA_START stands in.
  Spec d = s;
  d.extra = {intParam(84, 1, "DATA_START", {3})};
  Bytes b = build(d);
  BOOST_TEST_REQUIRE(b[16] == 3);
  b[16] = 0;
  checkAgainstSpec(parseC3d(b), d);
}

// Truncation at every length and thousands of random corruptions, over images in each
// processor format: the parser must return or throw kiip::Error, never crash (this test
// is meant to run under ASan/UBSan too).
BOOST_AUTO_TEST_CASE(truncation_and_corruption_never_crash) {
  std::vector<Bytes> images;
  {
    Spec s;
    s.frames = 3;
    images.push_back(build(s));
    s.proc = 85;
    s.is_float = false;
    s.scale = 0.1f;
    s.analog_channels = 2;
    s.analog_per_frame = 2;
    images.push_back(build(s));
    s.proc = 86;
    s.is_float = true;
    s.scale = -1.0f;
    s.trial = true;
    s.trial_start = 1;
    s.trial_end = 3;
    images.push_back(build(s));
    kiip::io::MarkerTrajectories t;
    t.rate = 50;
    t.labels = {"a", "b"};
    t.resize(3);
    t.setPoint(1, 1, kiip::Vec3d(1, 2, 3));
    images.push_back(kiip::io::encodeC3d(t));
  }
  std::size_t parsed = 0, rejected = 0;
  const auto attempt = [&](const Bytes& b) {
    try {
      const auto f = parseC3d(b);
      // Whatever loads is self-consistent.
      BOOST_TEST_REQUIRE(f.trajectories.xyz.size() == f.trajectories.frameCount() * f.trajectories.markerCount() * 3);
      BOOST_TEST_REQUIRE(f.trajectories.xyz.size() <= 3 * b.size());
      ++parsed;
    } catch (const kiip::Error&) {
      ++rejected;
    }
  };
  for (const Bytes& image : images) {
    for (std::size_t n = 0; n <= image.size(); ++n) attempt(Bytes(image.begin(), image.begin() + static_cast<std::ptrdiff_t>(n)));
  }
  std::mt19937 rng(20240611);
  for (int round = 0; round < 6000; ++round) {
    Bytes b = images[static_cast<std::size_t>(round) % images.size()];
    const int changes = 1 + static_cast<int>(rng() % 8);
    for (int c = 0; c < changes; ++c) {
      // Mostly the header and parameter section, where the structure is.
      const std::size_t limit = (rng() % 4 == 0) ? b.size() : std::min<std::size_t>(b.size(), 1536);
      const std::size_t at = rng() % limit;
      if (rng() % 2 == 0) b[at] = static_cast<std::uint8_t>(b[at] ^ (1u << (rng() % 8)));  // bit flip
      else b[at] = static_cast<std::uint8_t>(rng());                                       // garbage byte
    }
    attempt(b);
  }
  BOOST_TEST_MESSAGE("corruption loop: " << parsed << " parsed, " << rejected << " rejected");
  BOOST_TEST(parsed > 0u);
  BOOST_TEST(rejected > 0u);
}

BOOST_AUTO_TEST_SUITE_END()
