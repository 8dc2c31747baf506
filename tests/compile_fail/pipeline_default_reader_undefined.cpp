// expect: kiip: Kiip's reader is an incomplete type\. Without UseReader<>, Kiip<> reads the synthetic actor
#include <kiip/pipeline.hpp>

// Kiip<>'s default reader is the synthetic actor, which kiip/pipeline.hpp only declares.
kiip::Kiip<kiip::UseLog<kiip::NullLog>>* pipeline = nullptr;
auto size = sizeof(*pipeline);
