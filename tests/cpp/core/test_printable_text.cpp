// printable_text and the error classes that use it: a message quoting a corrupted file's bytes
// stays readable (and valid UTF-8 for Python), and valid UTF-8 passes unchanged.
#include "rigsense/core/printable_text.hpp"

#include <gtest/gtest.h>

#include "rigsense/core/errors.hpp"

using rigsense::printable_text;

TEST(PrintableText, KeepsAsciiTabNewlineAndValidUtf8) {
  EXPECT_EQ(printable_text("rig.json: byte 12\tline\n"), "rig.json: byte 12\tline\n");
  const std::string utf8 = "90\xc2\xb0 \xce\xbcs \xe2\x82\xac \xf0\x9f\x99\x82";  // 90° µs € 🙂
  EXPECT_EQ(printable_text(utf8), utf8);
}

TEST(PrintableText, EscapesInvalidUtf8AndControlBytes) {
  EXPECT_EQ(printable_text("a\xff"
                           "b"),
            "a\\xffb");
  EXPECT_EQ(printable_text("\x01\x1b[31m\x7f"), "\\x01\\x1b[31m\\x7f");
  EXPECT_EQ(printable_text("cut \xe2\x82"), "cut \\xe2\\x82");            // a sequence cut short
  EXPECT_EQ(printable_text("\xc0\xaf"), "\\xc0\\xaf");                    // overlong '/'
  EXPECT_EQ(printable_text("\xed\xa0\x80"), "\\xed\\xa0\\x80");           // a UTF-16 surrogate
  EXPECT_EQ(printable_text("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // above U+10FFFF
  EXPECT_EQ(printable_text("\xc3\xa9\xc3"), "\xc3\xa9\\xc3");             // é, then a lone lead
  EXPECT_EQ(printable_text(std::string("nul\0here", 8)), "nul\\x00here");
}

TEST(PrintableText, ErrorMessagesAreEscaped) {
  EXPECT_STREQ(rigsense::FileError(std::string("session.json:3: last read: '\xe3\x80'")).what(),
               "session.json:3: last read: '\\xe3\\x80'");
  EXPECT_STREQ(rigsense::InvalidArgument("payload: '\xff'").what(), "payload: '\\xff'");
  try {
    rigsense::require(false, "cells", "'", std::string("\x80"), "' is not a number");
    FAIL();
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "cells: '\\x80' is not a number");
  }
}
