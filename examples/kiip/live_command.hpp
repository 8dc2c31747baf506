// SPDX-License-Identifier: MIT
// The hook for `kiip live` (live.cpp) in the command table: built only when Boost.Asio/Beast
// and nlohmann::json are found (KIIP_HAVE_LIVE), so the tool builds without them.
#pragma once

namespace kiip::cli {
int runLive(int argc, char** argv);
extern const char* const liveHelp;
}  // namespace kiip::cli
