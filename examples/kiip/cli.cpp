// SPDX-License-Identifier: MIT
// Bodies of the shared pieces of the kiip tool (cli.hpp): terminal detection, reading an
// input file with its axes, and the joints CSV writer.
#include "cli.hpp"

#include <unistd.h>

#include <kiip/config.hpp>

namespace kiip::cli {

bool stdoutIsTerminal() noexcept { return isatty(STDOUT_FILENO) == 1; }

Progress::Progress(std::string_view label, std::size_t total)
    : label_(label), total_(total), enabled_(stdoutIsTerminal()) {}

void chooseAxes(InputFile& in, std::optional<io::UpAxis> up) {
  if (in.c3d) {
    in.axes = io::c3dAxisMapping(*in.c3d, &in.axesNote);
    in.axesSource = in.c3d->yScreen.empty() ? std::string("C3D default (no POINT:Y_SCREEN)")
                                            : "POINT:Y_SCREEN " + in.c3d->yScreen;
  } else {
    in.axes = io::trcAxisMapping();
    in.axesSource = "TRC default (OpenSim, y-up)";
    in.axesNote.clear();
  }
  if (up) {
    in.axes = {*up};
    in.axesSource = std::string("--up ") + std::string(io::toString(*up));
    in.axesNote.clear();
  }
}

InputFile readInput(const std::string& path, std::optional<io::UpAxis> up) {
  InputFile in;
  in.path = path;
  const std::string ext = extensionOf(path);
  if (ext == "c3d") {
    in.format = "C3D";
    io::C3dFile file = io::readC3d(path);
    in.trajectories = std::move(file.trajectories);
    in.c3d = std::move(file.info);
  } else if (ext == "trc") {
    in.format = "TRC";
    io::TrcHeader header;
    in.trajectories = io::readTrc(path, &header);
    in.trc = header;
  } else {
    throw UsageError("'" + path + "': the input must be a .c3d or .trc file");
  }
  chooseAxes(in, up);
  return in;
}

JointsCsv::JointsCsv(const std::string& path, const std::vector<std::string_view>& joint_names,
                     std::string_view last_column)
    : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) fail(("cannot open '" + path + "' for writing").c_str());
  buffer_ = "frame,time";
  const std::size_t joints = joint_names.empty() ? Traits::jointCount : joint_names.size();
  for (std::size_t j = 0; j < joints; ++j)
    for (char axis : {'x', 'y', 'z'}) {
      buffer_ += ',';
      buffer_ += joint_names.empty() ? Traits::jointName(j) : joint_names[j];
      buffer_ += '.';
      buffer_ += axis;
    }
  if (!last_column.empty()) {
    buffer_ += ',';
    buffer_ += last_column;
  }
  buffer_ += '\n';
}

JointsCsv::~JointsCsv() {
  if (file_ != nullptr) std::fclose(file_);
}

void JointsCsv::beginRow(std::size_t frame, double time) {
  buffer_ += std::to_string(frame);
  buffer_ += ',';
  appendNumber(buffer_, time);
}

void JointsCsv::joint(const Vec3d* p) {
  if (p == nullptr) {
    buffer_ += ",,,";
    return;
  }
  for (int a = 0; a < 3; ++a) {
    buffer_ += ',';
    appendNumber(buffer_, (*p)[a] == 0.0 ? 0.0 : (*p)[a]);
  }
}

void JointsCsv::cell(std::string_view text) {
  buffer_ += ',';
  buffer_ += text;
}

void JointsCsv::endRow() {
  buffer_ += '\n';
  flushIfFull();
}

void JointsCsv::flushIfFull() {
  if (buffer_.size() < (1u << 16)) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) failed_ = true;
  buffer_.clear();
}

void JointsCsv::close() {
  if (file_ == nullptr) return;
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    failed_ = true;
  buffer_.clear();
  if (std::fclose(file_) != 0) failed_ = true;
  file_ = nullptr;
  if (failed_) fail(("cannot write '" + path_ + "'").c_str());
}

}  // namespace kiip::cli
