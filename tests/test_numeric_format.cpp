// The one number grammar (grainscale/numeric_format.hpp) and the flags that use it.
#include "grainscale/numeric_format.hpp"

#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

#include "cli_runner.hpp"

using Catch::Matchers::Contains;
using grainscale::decimal_number_length;
using grainscale::parse_decimal;
using grainscale::parse_decimal_integer;

namespace {

std::string problem_of(const std::string& text) {
  std::string problem;
  return parse_decimal(text, problem) ? "(accepted)" : problem;
}

}  // namespace

TEST_CASE("parse_decimal accepts decimal numbers and nothing else") {
  std::string problem;
  for (const auto& [text, value] : std::vector<std::pair<std::string, double>>{{"0", 0.0},
                                                                               {"-0", -0.0},
                                                                               {"2.06e11", 2.06e11},
                                                                               {"+1.5", 1.5},
                                                                               {".5", 0.5},
                                                                               {"5.", 5.0},
                                                                               {"1E-3", 1e-3},
                                                                               {"2.2250738585072014e-308", DBL_MIN},
                                                                               {"1.7976931348623157e308", DBL_MAX}}) {
    INFO(text);
    const auto v = parse_decimal(text, problem);
    REQUIRE(v);
    CHECK(*v == value);  // exact: strtod of a decimal string, the reference conversion
  }
  for (const std::string& text : std::vector<std::string>{"0x10", "0X1p3", " 1", "1 ", "1e", "1e+", ".", "+", "1,5",
                                                          "2e11Pa", std::string("1\0garbage", 9)}) {
    INFO(text);
    CHECK_THAT(problem_of(text), Contains("is not a number in decimal notation"));
  }
  for (const char* text : {"inf", "-inf", "nan", "+NaN", "Infinity"}) {
    INFO(text);
    CHECK_THAT(problem_of(text), Contains("is not finite"));
  }
  CHECK_THAT(problem_of(""), Contains("is empty"));
  CHECK_THAT(problem_of("1e999"), Contains("is out of range"));
  CHECK_THAT(problem_of("-1e309"), Contains("is out of range"));
  CHECK_THAT(problem_of("1e-310"), Contains("is subnormal"));
  CHECK_THAT(problem_of("1e-400"), Contains("underflows to 0"));
}

TEST_CASE("decimal_number_length finds the number at the start of a unit string") {
  CHECK(decimal_number_length("10 cm") == 2);
  CHECK(decimal_number_length("2.5e-3m") == 6);
  CHECK(decimal_number_length("5e m") == 1);  // an incomplete exponent is not part of the number
  CHECK(decimal_number_length("inf m") == 0);
  CHECK(decimal_number_length("-.5") == 3);
  CHECK(decimal_number_length("0x10") == 1);  // "0", then "x10": the caller refuses it
}

TEST_CASE("parse_decimal_integer accepts decimal integers only") {
  std::string problem;
  CHECK(parse_decimal_integer("4000", problem) == 4000);
  CHECK(parse_decimal_integer("-7", problem) == -7);
  for (const char* text : {"0x10", "1e3", "1.0", "", "+", "12 "}) {
    INFO(text);
    CHECK_FALSE(parse_decimal_integer(text, problem));
  }
  CHECK_FALSE(parse_decimal_integer("99999999999999999999", problem));
  CHECK_THAT(problem, Contains("out of range"));
}

TEST_CASE("an empty GRAINSCALE_DB is refused, as an empty --db is") {
  grainscale::test::TempDir dir;
  const auto r = grainscale::test::run_cli_in(dir, "materials list", "", "GRAINSCALE_DB=");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("GRAINSCALE_DB is set but empty"));
  const auto add = grainscale::test::run_cli_in(
      dir, "materials add --name x --category metal --youngs 2e11 --poisson 0.3 --density 7800 --source s", "",
      "GRAINSCALE_DB=");
  CHECK(add.exit_code == 2);
  CHECK_THAT(add.err, Contains("GRAINSCALE_DB is set but empty"));
}

TEST_CASE("an empty flag value is refused, never read as 0 or as the default") {
  grainscale::test::TempDir dir;
  for (const std::string& args :
       {std::string("materials --db '' list"),
        std::string(
            "materials --db '' add --name x --category metal --youngs 2e11 --poisson 0.3 --density 7800 --source s"),
        std::string("collide --youngs 2e11 --poisson 0.29 --density 7700 --damping 2e-5 --radius 0.1 --speed ''"),
        std::string("collide --beta ''"), std::string("scale ''")}) {
    INFO(args);
    const auto r = grainscale::test::run_cli_in(dir, args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains("the value is empty"));
  }
}

// format_significant is printf's %.*g (C11 7.21.6.1): `digits` significant digits, rounded to
// nearest; the expected strings are worked out by hand from the values.
TEST_CASE("format_significant: printf %g to the given significant digits, nan and inf named") {
  using grainscale::format_significant;
  CHECK(format_significant(0.2942811647999999, 3) == "0.294");
  CHECK(format_significant(6.079810375626882, 3) == "6.08");
  CHECK(format_significant(0.019463039999999997, 3) == "0.0195");
  CHECK(format_significant(1.95e-5, 3) == "1.95e-05");
  CHECK(format_significant(2.06e11, 4) == "2.06e+11");
  CHECK(format_significant(-0.5, 6) == "-0.5");
  CHECK(format_significant(std::nan(""), 3) == "nan");
  CHECK(format_significant(std::numeric_limits<double>::infinity(), 3) == "inf");
  CHECK(format_significant(-std::numeric_limits<double>::infinity(), 3) == "-inf");
}
