// SPDX-License-Identifier: MIT
// The one lexer of the text formats (io/detail/text_parse.hpp): lines, words and tokens
// with the same line numbers under every line ending; failAt's messages; and the BVH
// reader's allocations, which follow the joints and never the keywords, numbers or frames.
#include <boost/test/unit_test.hpp>

#include <kiip/io/bvh.hpp>
#include <kiip/io/detail/parse_error.hpp>
#include <kiip/io/detail/text_parse.hpp>

#include <string>
#include <string_view>
#include <vector>

#include "allocation_counter.hpp"

namespace {

using kiip::io::detail::LineCursor;
using kiip::io::detail::TokenCursor;

struct Token {
  std::string text;
  std::size_t line;
};

std::vector<Token> tokensOf(std::string_view text) {
  TokenCursor lex(text);
  std::vector<Token> out;
  std::string_view token;
  while (lex.next(token)) out.push_back({std::string(token), lex.tokenLine()});
  return out;
}

/// A BVH file with `joints` joints in a chain and `frames` motion lines.
std::string chainBvh(int joints, int frames) {
  std::string text = "HIERARCHY\nROOT J0\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition "
                     "Zposition Zrotation Xrotation Yrotation\n";
  for (int j = 1; j < joints; ++j)
    text += "JOINT J" + std::to_string(j) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation "
            "Yrotation\n";
  text += "End Site\n{\nOFFSET 0 1 0\n}\n";
  text += std::string(static_cast<std::size_t>(joints), '}');
  text += "\nMOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.008333\n";
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < 3 * joints + 3; ++c) text += std::to_string(f % 7) + ".25 ";
    text += '\n';
  }
  return text;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(lexer)

BOOST_AUTO_TEST_CASE(tokens_carry_their_line_under_every_line_ending) {
  for (const std::string_view nl : {"\n", "\r\n", "\r"}) {
    std::string text = "A {B}}";
    text += nl;
    text += nl;
    text += "\tC  D{";
    text += nl;
    const std::vector<Token> t = tokensOf(text);
    BOOST_TEST_REQUIRE(t.size() == 8u);
    const char* const expected[] = {"A", "{", "B", "}", "}", "C", "D"};
    for (std::size_t i = 0; i < 5; ++i) {
      BOOST_TEST(t[i].text == expected[i]);
      BOOST_TEST(t[i].line == 1u);
    }
    BOOST_TEST(t[5].text == "C");
    BOOST_TEST(t[5].line == 3u);
    BOOST_TEST(t[6].text == "D");
    BOOST_TEST(t[7].text == "{");
  }
  // The end of the text is on the line after the last line break, as an editor shows it.
  TokenCursor lex("A\nB\n");
  std::string_view token;
  while (lex.next(token)) {
  }
  BOOST_TEST(lex.line() == 3u);
  TokenCursor no_break("A\nB");
  while (no_break.next(token)) {
  }
  BOOST_TEST(no_break.line() == 2u);
  BOOST_TEST(TokenCursor("").line() == 1u);
}

BOOST_AUTO_TEST_CASE(rest_of_line_and_next_line_hand_over_to_line_reading) {
  TokenCursor lex("ROOT  Hips: left {\r\n1 2\n\n3\r");
  std::string_view token, line;
  BOOST_TEST_REQUIRE(lex.next(token));
  BOOST_TEST(lex.restOfLine() == "Hips: left {");
  BOOST_TEST(lex.line() == 1u);
  BOOST_TEST(lex.remaining() == 7u);  // "1 2\n\n3\r"
  BOOST_TEST_REQUIRE(lex.nextLine(line));
  BOOST_TEST(line == "1 2");
  BOOST_TEST(lex.line() == 2u);
  BOOST_TEST_REQUIRE(lex.nextLine(line));
  BOOST_TEST(line.empty());
  BOOST_TEST_REQUIRE(lex.nextLine(line));
  BOOST_TEST(line == "3");
  BOOST_TEST(lex.line() == 4u);
  BOOST_TEST(!lex.nextLine(line));
}

BOOST_AUTO_TEST_CASE(words_split_at_any_blank) {
  std::vector<std::string_view> words;
  kiip::io::detail::splitBlanks(" \t1.5  -2\v x\f", words);
  BOOST_TEST_REQUIRE(words.size() == 3u);
  BOOST_TEST(words[0] == "1.5");
  BOOST_TEST(words[1] == "-2");
  BOOST_TEST(words[2] == "x");
  std::string_view rest = "   ", word;
  BOOST_TEST(!kiip::io::detail::nextWord(rest, word));
  BOOST_TEST(rest.empty());
  // LineCursor and TokenCursor agree on what a line is.
  const std::string_view text = "a\r\n\rb\n\nc";
  LineCursor lines(text);
  std::string_view line;
  std::size_t count = 0;
  while (lines.next(line)) ++count;
  BOOST_TEST(count == 5u);
  const std::vector<Token> t = tokensOf(text);
  BOOST_TEST_REQUIRE(t.size() == 3u);
  BOOST_TEST(t[1].line == 3u);
  BOOST_TEST(t[2].line == 5u);
}

BOOST_AUTO_TEST_CASE(parse_error_at_joins_text_and_numbers) {
  kiip::io::detail::ParseError error;
  BOOST_TEST(!error.failed());
  BOOST_TEST(error.status().isOk());
  BOOST_TEST(!error.at("walk.bvh", 12, "joint '", std::string("Hips"), "' has ", std::size_t{3},
                       " channels, not ", -1, '!'));
  BOOST_TEST(error.failed());
  BOOST_TEST(error.message() == "walk.bvh:12: joint 'Hips' has 3 channels, not -1!");
  BOOST_TEST(std::string(error.status().reason()) == error.message());
  BOOST_TEST((error.status().code() == kiip::StatusCode::InvalidInput));
  BOOST_TEST(!error.at("<memory>", 0, "no line"));
  BOOST_TEST(error.message() == "<memory>: no line");
  BOOST_TEST(!error.io("cannot open '", std::string("x.bvh"), "' for reading"));
  BOOST_TEST(error.message() == "cannot open 'x.bvh' for reading");
  BOOST_TEST((error.status().code() == kiip::StatusCode::ReaderFailed));
  // A message longer than a Status holds: the Status keeps its start, the message all of it.
  BOOST_TEST(!error.at("walk.bvh", 3, std::string(300, 'x')));
  BOOST_TEST(error.message().size() == 312u);
  BOOST_TEST(error.status().reason().size() == kiip::Status::kCapacity - 1);
  BOOST_TEST(error.message().starts_with(error.status().reason()));
}

BOOST_AUTO_TEST_CASE(bvh_reading_allocates_per_joint_not_per_keyword_or_frame) {
  if (!kiip::test::allocationsCounted) return;
  // The same hierarchy with 10 and 1,000 frames, and twice the joints: the reader's
  // allocations grow with the joints (a name, a channel list, the joint table) and not at
  // all with the frames (the motion table is reserved once) or the keywords and numbers.
  auto allocationsOf = [](const std::string& text) {
    const kiip::test::AllocationCounter counter;
    const kiip::io::BvhFile file = kiip::io::parseBvh(text);
    BOOST_TEST(file.values.size() == file.frames * file.channelCount());
    return counter.count();
  };
  const long long few_frames = allocationsOf(chainBvh(20, 10));
  const long long many_frames = allocationsOf(chainBvh(20, 1000));
  const long long twice_the_joints = allocationsOf(chainBvh(40, 10));
  BOOST_TEST(many_frames == few_frames);
  // A joint's name fits the small-string buffer, so each adds its channel list and, now and
  // then, a grown joint table and stack: at most 2 each, fewer than its ~14 tokens.
  BOOST_TEST(twice_the_joints - few_frames <= 2 * 20);
  BOOST_TEST(twice_the_joints > few_frames);
  BOOST_TEST(few_frames <= 2 * 20 + 30);
}

BOOST_AUTO_TEST_SUITE_END()
