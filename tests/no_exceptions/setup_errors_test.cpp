// SPDX-License-Identifier: MIT
// The set-up errors of setup_errors.hpp in the exception build: each Status case returns a
// non-Ok Status naming the problem (and throws nothing), each fail case throws kiip::Error
// naming it, each loader case returns a Status from its try* form and throws the same
// message from its throwing form. no_exceptions_main.cpp runs the same lists without
// exceptions.
#include <boost/test/unit_test.hpp>

#include <exception>
#include <string>

#include "setup_errors.hpp"

BOOST_AUTO_TEST_CASE(every_status_case_returns_its_reason_without_throwing) {
  const auto cases = kiip::test::statusCases();
  BOOST_TEST(cases.size() >= 30u);
  for (const kiip::test::StatusCase& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      kiip::Status status;
      BOOST_CHECK_NO_THROW(status = c.run());
      BOOST_TEST(!status.isOk(), "Ok (" << status.reason() << ")");
      BOOST_TEST(std::string(status.reason()).find(c.expected) != std::string::npos,
                 "'" << status.reason() << "' lacks '" << c.expected << "'");
    }
  }
}

BOOST_AUTO_TEST_CASE(good_set_up_is_accepted) {
  for (const kiip::test::StatusCase& c : kiip::test::okCases()) {
    BOOST_TEST_CONTEXT(c.name) {
      kiip::Status status{kiip::StatusCode::InvalidInput, "threw"};
      BOOST_CHECK_NO_THROW(status = c.run());
      BOOST_TEST(status.isOk(), status.reason());
    }
  }
}

BOOST_AUTO_TEST_CASE(every_fail_case_throws_kiip_error_with_its_message) {
  const auto cases = kiip::test::failCases();
  BOOST_TEST(cases.size() >= 15u);
  for (const kiip::test::FailCase& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      std::string message;
      bool threw_error = false;
      try {
        c.run();
      } catch (const kiip::Error& e) {
        threw_error = true;
        message = e.what();
      } catch (const std::exception& e) {
        message = std::string("another exception: ") + e.what();
      }
      BOOST_TEST(threw_error, "no kiip::Error (" << message << ")");
      BOOST_TEST(message.find(c.expected) != std::string::npos,
                 "'" << message << "' lacks '" << c.expected << "'");
    }
  }
}

BOOST_AUTO_TEST_CASE(every_loader_case_returns_the_status_its_throwing_form_throws) {
  const auto cases = kiip::test::loaderCases();
  BOOST_TEST(cases.size() >= 25u);
  for (const kiip::test::LoaderCase& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      kiip::Status status;
      BOOST_CHECK_NO_THROW(status = c.tryRun());
      const std::string reason(status.reason());
      BOOST_TEST(!status.isOk(), "Ok (" << reason << ")");
      BOOST_TEST(std::string(kiip::toString(status.code())) == std::string(kiip::toString(c.code)));
      BOOST_TEST(reason.find(c.expected) != std::string::npos,
                 "'" << reason << "' lacks '" << c.expected << "'");
      std::string message;
      bool threw_error = false;
      try {
        c.run();
      } catch (const kiip::Error& e) {
        threw_error = true;
        message = e.what();
      } catch (const std::exception& e) {
        message = std::string("another exception: ") + e.what();
      }
      BOOST_TEST(threw_error, "no kiip::Error (" << message << ")");
      BOOST_TEST(kiip::test::sameMessage(status, message),
                 "thrown '" << message << "', returned '" << reason << "'");
    }
  }
}
