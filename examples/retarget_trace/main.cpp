// SPDX-License-Identifier: MIT
// kiip_retarget_trace: the synthetic actor walks overground (heel strike, foot flat, toe off;
// 1 mm marker noise), is calibrated, solved and retargeted onto a character of other
// proportions with and without foot planting, and one foot's gait phases, heights and slide
// are written as an SVG plot (docs/images/foot_contact_trace.svg).
//
//   kiip_retarget_trace [OUT.svg] [--foot l|r] [--from SECONDS] [--seconds SECONDS]
//
// Every value plotted comes from the library: the heights and fitted speeds of the actor's
// heel and ball from the retargeter's own FootPhaseDetector (Retargeter::state()), the
// phases from CharacterPose::feet, the true flat phases from the actor (Actor::stances()).
#include <kiip/calibration/calibrate.hpp>
#include <kiip/retarget/actor_rig.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/character.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace {

using kiip::FullBody;
using kiip::Quality;
using kiip::Vec3d;
namespace rt = kiip::retarget;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One frame of the plotted foot.
struct Sample {
  double time = 0.0;      ///< seconds since the performance began
  double height = kNaN;   ///< actor heel (sole) above its base-pose height, averaged, m
  double ballHeight = kNaN;
  double speed = kNaN;    ///< the detector's fitted horizontal heel speed, m/s
  double ballSpeed = kNaN;
  bool contact = false;   ///< CharacterPose::feet[s].phase is Flat
  double planting = 0.0;  ///< CharacterPose::feet[s].planting
  double slidePlanted = kNaN;  ///< character ankle's travel along the floor since the contact began, m
  double slideFree = kNaN;     ///< the same without foot planting
  double slideActor = kNaN;    ///< the actor's solved ankle likewise, times the root scale
};

/// Largest slide and contact count, per foot or over both.
struct Slides {
  int contacts = 0;
  double planted = 0.0;
  double free = 0.0;
  double actor = 0.0;  ///< the actor's own ankle, times the root scale
};

double alongFloor(Vec3d v) {
  v.y() = 0.0;
  return v.norm();
}

/// A tick step of 1, 2 or 5 times a power of ten giving about `count` ticks over `range`.
double niceStep(double range, int count) {
  const double raw = range / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * power >= raw) return m * power;
  return 10.0 * power;
}

std::string format(const char* pattern, double value) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

/// A hand-written SVG: stacked panels over one time axis.
class Svg {
 public:
  static constexpr double width = 960, left = 78, right = 24;
  static constexpr double plotWidth = width - left - right;

  Svg(double t0, double t1, double height) : t0_(t0), t1_(t1) {
    out_ += format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"960\" height=\"%.0f\"", height);
    out_ += format(" viewBox=\"0 0 960 %.0f\" font-family=\"DejaVu Sans, Arial, sans-serif\""
                   " font-size=\"13\">\n", height);
    out_ += format("<rect width=\"960\" height=\"%.0f\" fill=\"white\"/>\n", height);
  }

  [[nodiscard]] double x(double t) const { return left + (t - t0_) / (t1_ - t0_) * plotWidth; }

  void text(double px, double py, const std::string& s, const char* attributes = "") {
    out_ += format("<text x=\"%.1f\"", px) + format(" y=\"%.1f\" ", py) + attributes + ">" + s +
            "</text>\n";
  }
  void raw(const std::string& s) { out_ += s; }

  /// A panel: its box from `top`, `h` high, y from `lo` to `hi`; title above it; contact
  /// bands; horizontal grid and tick labels.
  struct Panel {
    double top, h, lo, hi;
    [[nodiscard]] double y(double v) const { return top + h - (v - lo) / (hi - lo) * h; }
  };
  Panel panel(double top, double h, double lo, double hi, double step, const std::string& title,
              const std::vector<std::array<double, 2>>& bands, const char* tick_format) {
    const Panel p{top, h, lo, hi};
    const int id = ++panels_;
    out_ += "<clipPath id=\"c" + std::to_string(id) + "\">" + format("<rect x=\"%.1f\"", left) +
            format(" y=\"%.1f\"", top) + format(" width=\"%.1f\"", plotWidth) +
            format(" height=\"%.1f\"/></clipPath>\n", h);
    text(left, top - 28, title, "font-weight=\"bold\"");
    for (const auto& b : bands) {
      const double a = std::max(x(b[0]), left), e = std::min(x(b[1]), left + plotWidth);
      if (e <= a) continue;
      out_ += format("<rect x=\"%.1f\"", a) + format(" y=\"%.1f\"", top) +
              format(" width=\"%.1f\"", e - a) + format(" height=\"%.1f\" fill=\"#dcebf7\"/>\n", h);
    }
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      const double py = p.y(v);
      out_ += format("<line x1=\"%.1f\"", left) + format(" x2=\"%.1f\"", left + plotWidth) +
              format(" y1=\"%.1f\"", py) + format(" y2=\"%.1f\" stroke=\"#d0d0d0\"/>\n", py);
      text(left - 6, py + 4.5, format(tick_format, std::abs(v) < 1e-12 ? 0.0 : v),
           "text-anchor=\"end\"");
    }
    out_ += format("<rect x=\"%.1f\"", left) + format(" y=\"%.1f\"", top) +
            format(" width=\"%.1f\"", plotWidth) +
            format(" height=\"%.1f\" fill=\"none\" stroke=\"#404040\"/>\n", h);
    clip_ = id;
    return p;
  }

  /// A line through (time, value) points; NaN values lift the pen.
  void series(const Panel& p, const std::vector<Sample>& samples, double (*value)(const Sample&),
              const char* stroke, double stroke_width, const char* dashes = nullptr) {
    std::string d;
    bool down = false;
    for (const Sample& s : samples) {
      const double v = value(s);
      if (!std::isfinite(v)) {
        down = false;
        continue;
      }
      d += format(down ? "L%.1f" : "M%.1f", x(s.time)) + format(",%.1f ", p.y(v));
      down = true;
    }
    out_ += "<path clip-path=\"url(#c" + std::to_string(clip_) + ")\" fill=\"none\" stroke=\"" + stroke +
            format("\" stroke-width=\"%.1f\" stroke-linejoin=\"round\"", stroke_width) +
            (dashes != nullptr ? std::string(" stroke-dasharray=\"") + dashes + "\"" : std::string()) +
            " d=\"" + d +
            "\"/>\n";
  }
  void threshold(const Panel& p, double v, const char* stroke) {
    const double py = p.y(v);
    out_ += format("<line x1=\"%.1f\"", left) + format(" x2=\"%.1f\"", left + plotWidth) +
            format(" y1=\"%.1f\"", py) + format(" y2=\"%.1f\" stroke=\"", py) + stroke +
            "\" stroke-width=\"1.5\" stroke-dasharray=\"7 4\"/>\n";
  }
  /// Legend entries in a row, right-aligned in the panel's title line.
  struct Entry {
    std::string label;
    const char* colour;
    bool dashed;
    bool band;
  };
  void legend(const Panel& p, const std::vector<Entry>& entries) {
    // About 7 px per character at 12 px.
    double total = 0.0;
    for (const Entry& e : entries) total += 34.0 + 6.8 * static_cast<double>(e.label.size()) + 14.0;
    double px = std::max(left, left + plotWidth - total);
    const double py = p.top - 12;  // under the panel's title
    for (const Entry& e : entries) {
      if (e.band) {
        out_ += format("<rect x=\"%.1f\"", px) + format(" y=\"%.1f\" width=\"26\" height=\"10\"", py - 3) +
                " fill=\"#dcebf7\" stroke=\"#9ab8d4\"/>\n";
      } else {
        out_ += format("<line x1=\"%.1f\"", px) + format(" x2=\"%.1f\"", px + 26) +
                format(" y1=\"%.1f\"", py + 2) + format(" y2=\"%.1f\" stroke=\"", py + 2) + e.colour +
                "\" stroke-width=\"2\"" + (e.dashed ? " stroke-dasharray=\"7 4\"" : "") + "/>\n";
      }
      text(px + 32, py + 6, e.label, "font-size=\"12\"");
      px += 34.0 + 6.8 * static_cast<double>(e.label.size()) + 14.0;
    }
  }
  void timeAxis(const Panel& p, double step) {
    const double base = p.top + p.h;
    for (double t = std::ceil(t0_ / step - 1e-9) * step; t <= t1_ + 1e-9; t += step) {
      const double px = x(t);
      out_ += format("<line x1=\"%.1f\"", px) + format(" x2=\"%.1f\"", px) +
              format(" y1=\"%.1f\"", base) + format(" y2=\"%.1f\" stroke=\"#404040\"/>\n", base + 5);
      text(px, base + 19, format("%.1f", std::abs(t) < 1e-9 ? 0.0 : t), "text-anchor=\"middle\"");
    }
    text(left + plotWidth / 2, base + 40, "time since the performance began (s)",
         "text-anchor=\"middle\"");
  }

  [[nodiscard]] std::string finish() { return out_ + "</svg>\n"; }

 private:
  double t0_, t1_;
  int panels_ = 0;
  int clip_ = 0;
  std::string out_;
};

int usage() {
  std::fputs("usage: kiip_retarget_trace [OUT.svg] [--foot l|r] [--from SECONDS] [--seconds SECONDS]\n",
             stderr);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "foot_contact_trace.svg";
  std::size_t side = 0;
  double from = 0.0, seconds = 4.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--foot" && has_value) {
      const std::string foot = argv[++i];
      if (foot != "l" && foot != "r") return usage();
      side = foot == "l" ? 0 : 1;
    } else if (arg == "--from" && has_value) {
      from = std::atof(argv[++i]);
    } else if (arg == "--seconds" && has_value) {
      seconds = std::atof(argv[++i]);
    } else if (!arg.empty() && arg[0] != '-') {
      path = arg;
    } else {
      return usage();
    }
  }
  if (!(seconds > 0.0) || !(from >= 0.0)) return usage();

  // The walk of the foot-planting tests: 10 s overground at 1.3 m/s, 1 mm marker noise.
  const kiip::synth::Actor actor({.seed = 2, .gymSeconds = 12.0, .performanceSeconds = 10.0,
                                  .noiseMm = 1.0, .walk = {.enabled = true, .speed = 1.3}});
  kiip::MarkerFrame<double, 62> base, frame;
  actor.frame(actor.basePoseFrame(), base);
  const auto gym = kiip::synth::gymFrames<double>(actor);
  kiip::Calibration<double, FullBody> calibration;
  kiip::CalibrationReport<FullBody> report;
  if (const kiip::Status status = kiip::calibrate<kiip::SvdRotation>(
          base, std::span<const kiip::MarkerFrame<double, 62>>(gym), calibration, report);
      !status) {
    std::fprintf(stderr, "kiip_retarget_trace: calibration failed: %.*s\n",
                 static_cast<int>(status.reason().size()), status.reason().data());
    return 1;
  }
  const kiip::ActorSolver<double, FullBody, kiip::SvdRotation> solver(calibration);

  // The character of `kiip demo`: other proportions, an A-pose, another spine.
  const rt::Character character =
      kiip::synth::makeCharacter(actor.body(), kiip::synth::unlikeActorSpec()).character;
  rt::RetargetOptions on;
  rt::RetargetOptions off;
  off.footPlanting.enabled = false;
  rt::Retargeter<double> planted(character, calibration, on);
  rt::Retargeter<double> unplanted(character, calibration, off);
  rt::CharacterPose<double> a = planted.makePose(), b = unplanted.makePose();

  using Rig = rt::ActorRig<FullBody>;
  std::array<std::size_t, 2> ankle{};
  for (std::size_t s = 0; s < 2; ++s)
    ankle[s] = static_cast<std::size_t>(character.findRole(kiip::SidedRoles::ankle[s]));

  const double start_time = static_cast<double>(actor.performanceBegin()) / actor.rate();
  std::vector<Sample> samples;
  std::array<Slides, 2> take{};
  std::array<bool, 2> in_contact{false, false};
  const std::array<Vec3d, 2> zero{Vec3d::Zero(), Vec3d::Zero()};
  std::array<Vec3d, 2> start_planted = zero, start_free = zero, start_actor = zero;
  kiip::ActorPose<double, FullBody> pose;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    (void)solver.solve(frame, pose);
    planted.retarget(pose, a);
    unplanted.retarget(pose, b);
    Sample sample;
    sample.time = pose.time - start_time;
    for (std::size_t s = 0; s < 2; ++s) {
      const auto& actor_ankle = pose.joints[Rig::ankleJoint[s]];
      const rt::FootPhaseDetector& detector = planted.state().phases[s];

      // Slide as the tests measure it: travel along the floor since the flat phase began.
      const bool contact = a.feet[s].phase == rt::FootPhase::Flat;
      if (contact && !in_contact[s]) {
        ++take[s].contacts;
        start_planted[s] = a.worldPosition[ankle[s]];
        start_free[s] = b.worldPosition[ankle[s]];
        start_actor[s] = actor_ankle.position;
      }
      in_contact[s] = contact;
      double slide_planted = kNaN, slide_free = kNaN, slide_actor = kNaN;
      if (contact) {
        slide_planted = alongFloor(a.worldPosition[ankle[s]] - start_planted[s]);
        slide_free = alongFloor(b.worldPosition[ankle[s]] - start_free[s]);
        take[s].planted = std::max(take[s].planted, slide_planted);
        take[s].free = std::max(take[s].free, slide_free);
        slide_actor = planted.scale() * alongFloor(actor_ankle.position - start_actor[s]);
        take[s].actor = std::max(take[s].actor, slide_actor);
      }
      if (s != side) continue;
      sample.height = detector.height(0);
      sample.ballHeight = detector.height(1);
      sample.speed = detector.speed(0);
      sample.ballSpeed = detector.speed(1);
      sample.contact = contact;
      sample.planting = a.feet[s].planting;
      sample.slidePlanted = slide_planted;
      sample.slideFree = slide_free;
      sample.slideActor = slide_actor;
    }
    samples.push_back(sample);
  }
  // The true flat phases of the plotted foot (seconds since the performance began).
  std::vector<std::array<double, 2>> truth;
  for (const auto& st : actor.stances())
    if (static_cast<std::size_t>(st.side) == side)
      truth.push_back({st.initial ? 0.0 : st.footFlat, st.heelOff});

  // The plotted window: samples [first, last).
  const double to = std::min(from + seconds, samples.back().time);
  std::size_t first = 0, last = 0;
  while (first < samples.size() && samples[first].time < from - 1e-9) ++first;
  last = first;
  while (last < samples.size() && samples[last].time <= to + 1e-9) ++last;
  if (last - first < 2) {
    std::fprintf(stderr, "kiip_retarget_trace: no frames between %.2f s and %.2f s\n", from, to);
    return 2;
  }
  const std::vector<Sample> shown(samples.begin() + static_cast<std::ptrdiff_t>(first),
                                  samples.begin() + static_cast<std::ptrdiff_t>(last));
  std::vector<std::array<double, 2>> bands;
  Slides window;
  double lowest = 0.0, highest = 0.0, fastest = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const Sample& s = samples[i];
    const bool began = s.contact && (i == 0 || !samples[i - 1].contact);
    if (began) ++window.contacts;  // a contact under way when the window opens is not counted
    if (s.contact && (began || i == first)) bands.push_back({s.time, s.time});
    if (s.contact) bands.back()[1] = i + 1 < last ? samples[i + 1].time : s.time;
    if (std::isfinite(s.slidePlanted)) window.planted = std::max(window.planted, s.slidePlanted);
    if (std::isfinite(s.slideFree)) window.free = std::max(window.free, s.slideFree);
    if (std::isfinite(s.slideActor)) window.actor = std::max(window.actor, s.slideActor);
    for (double h : {s.height, s.ballHeight})
      if (std::isfinite(h)) {
        lowest = std::min(lowest, h);
        highest = std::max(highest, h);
      }
    for (double v : {s.speed, s.ballSpeed})
      if (std::isfinite(v)) fastest = std::max(fastest, v);
  }

  const rt::FootPhaseDetector& detector = planted.state().phases[side];
  const double exit_factor = on.footPlanting.phases.exitFactor;
  const double enter_height = detector.enterHeight(), enter_speed = detector.enterSpeed();
  const char* const foot_name = side == 0 ? "left" : "right";
  Svg svg(from, to, 870);
  svg.text(Svg::left, 24, std::string("Foot contact and foot planting, ") + foot_name + " foot",
           "font-size=\"15\" font-weight=\"bold\"");
  svg.text(Svg::left, 44,
           format("Synthetic actor walking overground at 1.3 m/s, 1 mm marker noise; kiip demo's "
                  "character (0.85x, legs 0.9x, A-pose 40 deg), root scale %.3f. Shaded: detected "
                  "flat; black bars: true flat.",
                  planted.scale()),
           "font-size=\"12\" fill=\"#404040\"");
  // Heel and ball heights, mm (cut at 60 mm: the swing is much higher, the thresholds low).
  {
    const double lo = std::floor(std::min(-5.0, lowest * 1e3) / 5.0) * 5.0;
    const double hi = std::min(60.0, std::ceil(std::max(20.0, highest * 1e3) / 10.0) * 10.0);
    const auto p = svg.panel(100, 170, lo, hi, niceStep(hi - lo, 5),
                             "Actor heel and ball (sole points) above their base pose, averaged "
                             "over 3 frames (mm)",
                             bands, "%.0f");
    for (const auto& t : truth) {
      const double a0 = std::max(svg.x(t[0]), Svg::left), a1 = std::min(svg.x(t[1]), Svg::left + Svg::plotWidth);
      if (a1 > a0)
        svg.raw(format("<rect x=\"%.1f\"", a0) + format(" y=\"%.1f\"", p.top + 2) +
                format(" width=\"%.1f\" height=\"5\" fill=\"#202020\"/>\n", a1 - a0));
    }
    svg.threshold(p, enter_height * 1e3, "#e08a00");
    svg.threshold(p, exit_factor * enter_height * 1e3, "#c0392b");
    svg.series(p, shown, [](const Sample& s) { return s.height * 1e3; }, "#1f3b73", 1.8);
    svg.series(p, shown, [](const Sample& s) { return s.ballHeight * 1e3; }, "#8e44ad", 1.8);
    svg.legend(p, {{"heel", "#1f3b73", false, false},
                   {"ball", "#8e44ad", false, false},
                   {format("down below %.1f mm", enter_height * 1e3), "#e08a00", true, false},
                   {format("up above %.1f mm", exit_factor * enter_height * 1e3), "#c0392b", true, false}});
  }
  // Fitted horizontal speeds, m/s (cut at 0.5 m/s).
  {
    const double hi = std::min(0.5, std::max(0.2, std::ceil(fastest * 10.0) / 10.0));
    const auto p = svg.panel(330, 140, 0.0, hi, niceStep(hi, 5),
                             "Horizontal speed of heel and ball, least-squares line over 7 frames (m/s; axis cut at 0.5)",
                             bands, "%.2f");
    svg.threshold(p, enter_speed, "#e08a00");
    svg.threshold(p, exit_factor * enter_speed, "#c0392b");
    svg.series(p, shown, [](const Sample& s) { return s.speed; }, "#1f3b73", 1.8);
    svg.series(p, shown, [](const Sample& s) { return s.ballSpeed; }, "#8e44ad", 1.8);
    svg.legend(p, {{"heel", "#1f3b73", false, false},
                   {"ball", "#8e44ad", false, false},
                   {format("slow below %.3f m/s", enter_speed), "#e08a00", true, false},
                   {format("fast above %.3f m/s", exit_factor * enter_speed), "#c0392b", true, false}});
  }
  // The character's slide, mm.
  {
    const double hi =
        std::max(5.0, std::ceil(std::max(window.free, window.actor) * 1e3 * 1.1 / 5.0) * 5.0);
    const auto p = svg.panel(530, 170, 0.0, hi, niceStep(hi, 5),
                             "Character ankle: travel along the floor since the flat phase began (mm)",
                             bands, "%.0f");
    svg.series(p, shown, [](const Sample& s) { return s.slideFree * 1e3; }, "#8e44ad", 2.4);
    svg.series(p, shown, [](const Sample& s) { return s.slideActor * 1e3; }, "#202020", 1.2,
               "4 3");
    svg.series(p, shown, [](const Sample& s) { return s.slidePlanted * 1e3; }, "#1e8449", 2.4);
    svg.text(Svg::left + 8, p.top + 18,
             format("largest in this window: %.2f mm with foot planting, ", window.planted * 1e3) +
                 format("%.1f mm without", window.free * 1e3),
             "font-size=\"12\" fill=\"#1e8449\"");
    svg.legend(p, {{"actor's ankle x root scale", "#202020", true, false},
                   {"without foot planting", "#8e44ad", false, false},
                   {"with foot planting", "#1e8449", false, false},
                   {"flat (detector)", "#dcebf7", false, true}});
  }
  // The planting weight.
  {
    const auto p = svg.panel(760, 50, 0.0, 1.0, 1.0, "Planting weight (0 free, 1 pinned)", bands,
                             "%.0f");
    svg.series(p, shown, [](const Sample& s) { return s.planting; }, "#1e8449", 1.8);
    svg.timeAxis(p, 0.5);
  }
  const std::string text = svg.finish();
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr || std::fwrite(text.data(), 1, text.size(), file) != text.size() ||
      std::fclose(file) != 0) {
    std::fprintf(stderr, "kiip_retarget_trace: cannot write %s\n", path.c_str());
    return 1;
  }

  const Slides both{take[0].contacts + take[1].contacts, std::max(take[0].planted, take[1].planted),
                    std::max(take[0].free, take[1].free)};
  const double both_actor = std::max(take[0].actor, take[1].actor);
  std::printf("%s foot, %.1f to %.1f s: %d flat phases, slide at most %.2f mm with foot planting, "
              "%.1f mm without (actor's ankle x root scale %.1f mm); whole take (%.0f s, both "
              "feet): %d flat phases, %.2f / %.1f / %.1f mm; root scale %.4f; wrote %s\n",
              foot_name, from, to, window.contacts, window.planted * 1e3, window.free * 1e3,
              window.actor * 1e3, samples.back().time, both.contacts, both.planted * 1e3,
              both.free * 1e3, both_actor * 1e3, planted.scale(), path.c_str());
  return 0;
}
