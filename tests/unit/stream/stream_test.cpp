// SPDX-License-Identifier: MIT
// The live protocols' encoders and decoders (include/kiip/stream): OSC 1.0 packets byte for
// byte against the specification's own examples, VMC bundles byte for byte, the Foxglove
// message-data header and JSON operations, the coordinate changes, malformed packets
// rejected with a reason, and no allocation in any of it.
#include <boost/test/unit_test.hpp>

#include <kiip/stream/foxglove.hpp>
#include <kiip/stream/json_writer.hpp>
#include <kiip/stream/osc.hpp>
#include <kiip/stream/vmc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "allocation_counter.hpp"

namespace osc = kiip::stream::osc;
namespace vmc = kiip::stream::vmc;
namespace fox = kiip::stream::foxglove;

namespace {

std::vector<unsigned char> bytes(std::span<const char> packet) {
  return {packet.begin(), packet.end()};
}
std::vector<unsigned char> bytes(std::initializer_list<int> list) {
  std::vector<unsigned char> out;
  for (int b : list) out.push_back(static_cast<unsigned char>(b));
  return out;
}
void append(std::vector<unsigned char>& to, std::string_view text) {
  to.insert(to.end(), text.begin(), text.end());
}

}  // namespace

BOOST_AUTO_TEST_SUITE(stream_osc)

// The OSC 1.0 specification's first example message, byte for byte.
BOOST_AUTO_TEST_CASE(the_specification_frequency_example_is_byte_exact) {
  std::array<char, 64> buffer{};
  osc::Writer w(buffer);
  w.message("/oscillator/4/frequency", 440.0f);
  BOOST_TEST(w.ok());
  const auto expected =
      bytes({0x2f, 0x6f, 0x73, 0x63, 0x69, 0x6c, 0x6c, 0x61, 0x74, 0x6f, 0x72, 0x2f, 0x34, 0x2f,
             0x66, 0x72, 0x65, 0x71, 0x75, 0x65, 0x6e, 0x63, 0x79, 0x00, 0x2c, 0x66, 0x00, 0x00,
             0x43, 0xdc, 0x00, 0x00});
  BOOST_TEST(bytes(w.packet()) == expected, boost::test_tools::per_element());
}

// The specification's second example: int32, string and floats.
BOOST_AUTO_TEST_CASE(the_specification_foo_example_is_byte_exact) {
  std::array<char, 64> buffer{};
  osc::Writer w(buffer);
  w.message("/foo", std::int32_t(1000), std::int32_t(-1), std::string_view("hello"), 1.234f,
            5.678f);
  BOOST_TEST(w.ok());
  const auto expected =
      bytes({0x2f, 0x66, 0x6f, 0x6f, 0x00, 0x00, 0x00, 0x00, 0x2c, 0x69, 0x69, 0x73, 0x66, 0x66,
             0x00, 0x00, 0x00, 0x00, 0x03, 0xe8, 0xff, 0xff, 0xff, 0xff, 0x68, 0x65, 0x6c, 0x6c,
             0x6f, 0x00, 0x00, 0x00, 0x3f, 0x9d, 0xf3, 0xb6, 0x40, 0xb5, 0xb2, 0x2d});
  BOOST_TEST(bytes(w.packet()) == expected, boost::test_tools::per_element());

  // And back.
  int seen = 0;
  const osc::ParseResult r = osc::parse(w.packet(), [&](osc::Message m) {
    ++seen;
    BOOST_TEST(m.address() == "/foo");
    BOOST_TEST(m.typeTags() == "iisff");
    osc::Argument a;
    BOOST_TEST(m.next(a));
    BOOST_TEST(a.integer == 1000);
    BOOST_TEST(m.next(a));
    BOOST_TEST(a.integer == -1);
    BOOST_TEST(m.next(a));
    BOOST_TEST(a.text == "hello");
    BOOST_TEST(m.next(a));
    BOOST_TEST(a.real == double(1.234f));
    BOOST_TEST(m.next(a));
    BOOST_TEST(a.real == double(5.678f));
    BOOST_TEST(!m.next(a));
  });
  BOOST_TEST(static_cast<bool>(r));
  BOOST_TEST(seen == 1);
}

BOOST_AUTO_TEST_CASE(bundles_nest_and_carry_element_sizes_and_time_tags) {
  std::array<char, 256> buffer{};
  osc::Writer w(buffer);
  w.beginBundle(0x0102030405060708ull);
  w.message("/a", std::int32_t(7));
  w.beginBundle();
  w.message("/b", 2.5, std::int64_t(-3), true, false);
  w.endBundle();
  w.endBundle();
  BOOST_TEST(w.ok());
  std::vector<unsigned char> expected;
  append(expected, std::string_view("#bundle\0", 8));
  for (int b : {1, 2, 3, 4, 5, 6, 7, 8}) expected.push_back(static_cast<unsigned char>(b));
  for (int b : {0, 0, 0, 12}) expected.push_back(static_cast<unsigned char>(b));
  append(expected, std::string_view("/a\0\0,i\0\0\0\0\0\x07", 12));
  // Inner bundle: 16 header + 4 size + message (4 + 8 + 8 + 8) = 48.
  for (int b : {0, 0, 0, 48}) expected.push_back(static_cast<unsigned char>(b));
  append(expected, std::string_view("#bundle\0\0\0\0\0\0\0\0\x01", 16));
  for (int b : {0, 0, 0, 28}) expected.push_back(static_cast<unsigned char>(b));
  append(expected, std::string_view("/b\0\0,dhTF\0\0\0", 12));
  for (int b : {0x40, 0x04, 0, 0, 0, 0, 0, 0}) expected.push_back(static_cast<unsigned char>(b));
  for (int b : {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xfd})
    expected.push_back(static_cast<unsigned char>(b));
  BOOST_TEST(bytes(w.packet()) == expected, boost::test_tools::per_element());

  std::vector<std::string> addresses;
  std::vector<std::uint64_t> tags;
  const osc::ParseResult r = osc::parse(w.packet(), [&](osc::Message m) {
    addresses.emplace_back(m.address());
    tags.push_back(m.timeTag());
    osc::Argument a;
    while (m.next(a)) {
    }
    BOOST_TEST(m.error() == nullptr);
  });
  BOOST_TEST(static_cast<bool>(r));
  BOOST_TEST(addresses == (std::vector<std::string>{"/a", "/b"}), boost::test_tools::per_element());
  BOOST_TEST(tags[0] == 0x0102030405060708ull);
  BOOST_TEST(tags[1] == osc::immediately);
}

BOOST_AUTO_TEST_CASE(a_packet_that_does_not_fit_is_reported_not_truncated_silently) {
  std::array<char, 20> buffer{};
  osc::Writer w(buffer);
  w.message("/oscillator/4/frequency", 440.0f);
  BOOST_TEST(!w.ok());
  w.clear();
  w.beginBundle();
  BOOST_TEST(!w.ok());  // open bundle
  w.endBundle();
  BOOST_TEST(w.ok());
}

BOOST_AUTO_TEST_CASE(malformed_packets_are_rejected_with_a_reason) {
  const auto reject = [](std::string_view packet) {
    const osc::ParseResult r = osc::parse(std::span<const char>(packet.data(), packet.size()),
                                          [](osc::Message) {});
    return r.error != nullptr ? std::string(r.error) : std::string();
  };
  BOOST_TEST(reject("") != "");
  BOOST_TEST(reject("abc") != "");                         // not a multiple of 4
  BOOST_TEST(reject(std::string_view("xyz\0", 4)) != "");  // no leading '/'
  BOOST_TEST(reject(std::string_view("/abc", 4)) != "");  // address not terminated
  BOOST_TEST(reject(std::string_view("/a\0\0i\0\0\0", 8)) != "");  // tags without ','
  BOOST_TEST(reject(std::string_view("#bundle\0\0\0\0\0\0\0\0\1\0\0\0\x40", 20)) != "");
  BOOST_TEST(reject(std::string_view("#bundlX\0\0\0\0\0\0\0\0\1", 16)) != "");
  // A message whose argument data is short: parse accepts the envelope, next() reports.
  const std::string_view short_args("/a\0\0,ff\0\0\0\0\0", 12);
  bool failed = false;
  osc::parse(std::span<const char>(short_args.data(), short_args.size()), [&](osc::Message m) {
    osc::Argument a;
    BOOST_TEST(m.next(a));
    failed = !m.next(a) && m.error() != nullptr;
  });
  BOOST_TEST(failed);
  // Every prefix of a valid bundle is rejected, except those ending on an element boundary
  // (an empty bundle, the bundle with its first element), and nothing is read out of bounds.
  std::array<char, 256> buffer{};
  osc::Writer w(buffer);
  w.beginBundle();
  vmc::writeBone(w, "Hips", {});
  vmc::writeTime(w, 1.f);
  w.endBundle();
  for (std::size_t n = 0; n < w.size(); ++n) {
    const osc::ParseResult r = osc::parse(w.packet().first(n), [](osc::Message m) {
      osc::Argument a;
      while (m.next(a)) {
      }
    });
    const bool boundary = n == 16 || n == 16 + 4 + 68;
    BOOST_TEST((r.error != nullptr) != boundary);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(stream_vmc)

BOOST_AUTO_TEST_CASE(a_frame_bundle_is_byte_exact) {
  std::array<char, 512> buffer{};
  osc::Writer w(buffer);
  w.beginBundle();
  vmc::writeTime(w, 1.5f);
  vmc::UnityTransform t;
  t.p = {1.f, 2.f, -0.5f};
  t.q = {0.f, 0.f, 0.f, 1.f};
  vmc::writeBone(w, "Hips", t);
  w.endBundle();
  BOOST_TEST(w.ok());
  std::vector<unsigned char> expected;
  append(expected, std::string_view("#bundle\0\0\0\0\0\0\0\0\x01", 16));
  for (int b : {0, 0, 0, 20}) expected.push_back(static_cast<unsigned char>(b));
  append(expected, std::string_view("/VMC/Ext/T\0\0,f\0\0", 16));
  for (int b : {0x3f, 0xc0, 0, 0}) expected.push_back(static_cast<unsigned char>(b));
  // "/VMC/Ext/Bone/Pos" 17 chars -> 20; ",sfffffff" 9 -> 12; "Hips" -> 8; 7 floats 28.
  for (int b : {0, 0, 0, 68}) expected.push_back(static_cast<unsigned char>(b));
  append(expected, std::string_view("/VMC/Ext/Bone/Pos\0\0\0,sfffffff\0\0\0Hips\0\0\0\0", 40));
  for (int b : {0x3f, 0x80, 0, 0, 0x40, 0, 0, 0, 0xbf, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                0, 0x3f, 0x80, 0, 0})
    expected.push_back(static_cast<unsigned char>(b));
  BOOST_TEST(bytes(w.packet()) == expected, boost::test_tools::per_element());

  vmc::BoneSample bone;
  int bones = 0;
  osc::parse(w.packet(), [&](osc::Message m) {
    if (vmc::decodeBone(m, bone)) ++bones;
  });
  BOOST_TEST(bones == 1);
  BOOST_TEST(bone.name == "Hips");
  BOOST_TEST(!bone.root);
  BOOST_TEST(bone.transform.p[2] == -0.5f);
}

BOOST_AUTO_TEST_CASE(available_and_root_messages_follow_the_spec) {
  std::array<char, 256> buffer{};
  osc::Writer w(buffer);
  vmc::writeAvailable(w, true, vmc::CalibrationState::Calibrated, true);
  std::vector<unsigned char> expected;
  append(expected, std::string_view("/VMC/Ext/OK\0,iiii\0\0\0", 20));
  for (int v : {1, 3, 0, 1})
    for (int b : {0, 0, 0, v}) expected.push_back(static_cast<unsigned char>(b));
  BOOST_TEST(bytes(w.packet()) == expected, boost::test_tools::per_element());

  w.clear();
  vmc::writeRoot(w, {});
  vmc::BoneSample root;
  osc::parse(w.packet(), [&](osc::Message m) { BOOST_TEST(vmc::decodeBone(m, root)); });
  BOOST_TEST(root.root);
  BOOST_TEST(root.name == "root");
  BOOST_TEST(root.transform.q[3] == 1.f);
}

// Unity's frame is Kiip's with x mirrored: points map by S = diag(-1, 1, 1), rotations by
// S R S; the quaternion rule must agree with that matrix identity, and invert exactly.
BOOST_AUTO_TEST_CASE(the_unity_mirror_maps_rotations_as_s_r_s) {
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  for (int k = 0; k < 20; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
    const Eigen::Vector3d p = Eigen::Vector3d::Random();
    const vmc::UnityTransform t = vmc::toUnity(p, q);
    const Eigen::Quaterniond qu(double(t.q[3]), double(t.q[0]), double(t.q[1]), double(t.q[2]));
    const Eigen::Matrix3d expected = S * q.toRotationMatrix() * S;
    BOOST_TEST((qu.toRotationMatrix() - expected).norm() < 1e-6);
    BOOST_TEST(std::abs(double(t.p[0]) + p.x()) < 1e-6);
    Eigen::Vector3d back_p;
    Eigen::Quaterniond back_q;
    vmc::fromUnity(t, back_p, back_q);
    BOOST_TEST((back_p - p).norm() < 1e-6);
    BOOST_TEST(back_q.angularDistance(q) < 1e-6);
    // A point rotated in Kiip and then mirrored equals the mirrored point rotated in Unity.
    const Eigen::Vector3d a = Eigen::Vector3d::Random();
    BOOST_TEST((S * (q * a) - qu * (S * a)).norm() < 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(every_limb_role_has_a_humanoid_bone_and_names_are_unity_s) {
  BOOST_TEST(*vmc::humanBoneName(kiip::SkeletonRole::Hips) == "Hips");
  BOOST_TEST(*vmc::humanBoneName(kiip::SkeletonRole::ShoulderLeft) == "LeftUpperArm");
  BOOST_TEST(*vmc::humanBoneName(kiip::SkeletonRole::KneeRight) == "RightLowerLeg");
  BOOST_TEST(*vmc::humanBoneName(kiip::SkeletonRole::ToeLeft) == "LeftToes");
  BOOST_TEST(!vmc::humanBoneName(kiip::SkeletonRole::ForearmRollLeft).has_value());
  BOOST_TEST(!vmc::humanBoneName(kiip::SkeletonRole::None).has_value());
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(stream_foxglove)

BOOST_AUTO_TEST_CASE(the_message_data_header_is_little_endian_and_exact) {
  std::array<char, fox::messageDataHeaderSize> h{};
  fox::writeMessageDataHeader(h, 0x01020304u, 0x1122334455667788ull);
  const auto expected = bytes({0x01, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33,
                               0x22, 0x11});
  BOOST_TEST(bytes(std::span<const char>(h)) == expected, boost::test_tools::per_element());
  std::uint32_t sub = 0;
  std::uint64_t ns = 0;
  BOOST_TEST(fox::readMessageDataHeader(h, sub, ns));
  BOOST_TEST(sub == 0x01020304u);
  BOOST_TEST(ns == 0x1122334455667788ull);
  h[0] = 2;
  BOOST_TEST(!fox::readMessageDataHeader(h, sub, ns));
}

BOOST_AUTO_TEST_CASE(server_info_and_advertise_are_the_protocol_s_json) {
  std::array<char, 1024> buffer{};
  kiip::stream::JsonWriter w(buffer);
  fox::writeServerInfo(w, "kiip live", "s1");
  BOOST_TEST(w.ok());
  BOOST_TEST(w.text() ==
             R"({"op":"serverInfo","name":"kiip live","capabilities":[],"supportedEncodings":["json"],"metadata":{},"sessionId":"s1"})");
  w.clear();
  const std::array<fox::Channel, 1> channels{
      fox::Channel{3, "/actor/joints", "json", "foxglove.FrameTransforms", "{}", "jsonschema"}};
  fox::writeAdvertise(w, channels);
  BOOST_TEST(w.text() ==
             R"({"op":"advertise","channels":[{"id":3,"topic":"/actor/joints","encoding":"json","schemaName":"foxglove.FrameTransforms","schema":"{}","schemaEncoding":"jsonschema"}]})");
}

BOOST_AUTO_TEST_CASE(a_frame_transform_and_a_scene_entity_are_exact) {
  std::array<char, 4096> buffer{};
  kiip::stream::JsonWriter w(buffer);
  fox::writeFrameTransform(w, 1500000000ull, "world", "actor/knee_l",
                           Eigen::Vector3d(0.1, -0.25, 1e-9), Eigen::Quaterniond::Identity());
  BOOST_TEST(w.text() ==
             R"({"timestamp":{"sec":1,"nsec":500000000},"parent_frame_id":"world","child_frame_id":"actor/knee_l","translation":{"x":0.1,"y":-0.25,"z":1e-09},"rotation":{"x":0,"y":0,"z":0,"w":1}})");
  w.clear();
  {
    fox::SceneEntityWriter e(w, 0, "world", "m");
    e.begin(fox::SceneEntityWriter::Lines);
    e.beginLine(2, 0.01, {1, 0, 0, 1});
    e.point(Eigen::Vector3d(1, 2, 3));
    e.endLine();
    e.endPrimitives();
    e.end();
  }
  BOOST_TEST(w.ok());
  BOOST_TEST(w.text() ==
             R"({"timestamp":{"sec":0,"nsec":0},"frame_id":"world","id":"m","lifetime":{"sec":0,"nsec":0},"frame_locked":false,"metadata":[],"lines":[{"type":2,"pose":{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}},"thickness":0.01,"scale_invariant":false,"color":{"r":1,"g":0,"b":0,"a":1},"colors":[],"indices":[],"points":[{"x":1,"y":2,"z":3}]}],"arrows":[],"cubes":[],"spheres":[],"cylinders":[],"triangles":[],"texts":[],"models":[]})");
}

BOOST_AUTO_TEST_CASE(json_strings_are_escaped_and_non_finite_numbers_are_null) {
  std::array<char, 256> buffer{};
  kiip::stream::JsonWriter w(buffer);
  w.beginArray();
  w.value("a\"b\\c\n");
  w.value(std::nan(""));
  w.value(-0.0);
  w.value(std::int64_t(-12));
  w.endArray();
  BOOST_TEST(w.text() == R"(["a\"b\\c\u000a",null,0,-12])");
  std::array<char, 4> tiny{};
  kiip::stream::JsonWriter small(tiny);
  small.beginArray();
  small.value("long");
  small.endArray();
  BOOST_TEST(!small.ok());
}

// Kiip y-up to Foxglove z-up is a proper rotation; applied to a quaternion it must equal
// C R C^T for the matrix C of the point map.
BOOST_AUTO_TEST_CASE(the_z_up_change_is_a_rotation_applied_alike_to_points_and_rotations) {
  Eigen::Matrix3d C;
  C << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  BOOST_TEST(std::abs(C.determinant() - 1.0) < 1e-15);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d p = Eigen::Vector3d::Random();
    BOOST_TEST((fox::toFoxglove(p) - C * p).norm() < 1e-15);
    const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
    BOOST_TEST((fox::toFoxglove(q).toRotationMatrix() - C * q.toRotationMatrix() * C.transpose())
                   .norm() < 1e-12);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(encoding_and_decoding_never_allocate) {
  std::array<char, 8192> buffer{};
  std::array<char, 8192> json{};
  const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
  const kiip::test::AllocationCounter counter;
  double sum = 0.0;
  for (int frame = 0; frame < 100; ++frame) {
    osc::Writer w(buffer);
    w.beginBundle();
    vmc::writeAvailable(w, true, vmc::CalibrationState::Calibrated, true);
    vmc::writeTime(w, float(frame));
    for (int b = 0; b < 20; ++b) vmc::writeBone(w, "LeftUpperArm", vmc::toUnity(Eigen::Vector3d(1, 2, 3), q));
    w.endBundle();
    osc::parse(w.packet(), [&](osc::Message m) {
      vmc::BoneSample bone;
      if (vmc::decodeBone(m, bone)) sum += double(bone.transform.q[3]);
    });
    kiip::stream::JsonWriter j(json);
    j.beginObject();
    j.key("transforms");
    j.beginArray();
    for (int b = 0; b < 20; ++b)
      fox::writeFrameTransform(j, 1, "world", "x", fox::toFoxglove(Eigen::Vector3d(1, 2, 3)),
                               fox::toFoxglove(q));
    j.endArray();
    j.endObject();
    sum += double(j.size());
  }
  BOOST_TEST(sum > 0.0);
  if (kiip::test::allocationsCounted) BOOST_TEST(counter.count() == 0);
}
