// Table-driven over every parameter every problem declares: a value just outside its declared
// range (below and above), NaN and a value of the wrong type (on the command line and in TOML)
// are each refused with an InputError naming the parameter, and the range's own bounds pass.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "solver/core/error.hpp"
#include "verification/registry.hpp"
#include "verification/runner/param_units.hpp"
#include "verification/runner/run_loop.hpp"

using namespace aprsph;
using namespace aprsph::verification;

namespace {

struct Case {
  std::string what;   // "below range", ...
  std::string value;  // --set text, or a TOML line when toml is set
  bool toml = false;
};

// The error of applying the case to a copy of the declared set and validating it ("" if none).
std::string error_of(const ParamSet& declared, const std::string& key, const Case& c) {
  ParamSet p = declared;
  try {
    if (c.toml) p.load_toml_string("\"" + key + "\" = " + c.value, "table");
    else p.set_override(key + "=" + c.value);
    p.validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// One past a bound, outward: the bound itself when it is open, the next representable number
// (the next integer) when it is closed, and an infinity when the side is unbounded.
std::string beyond(double bound, bool open, double outward, bool integer) {
  if (!std::isfinite(bound)) return outward < 0 ? "-inf" : "inf";
  if (integer) return std::to_string(static_cast<long>(open ? bound : bound + outward));
  return ParamSet::value_text(open ? bound : std::nextafter(bound, outward * INFINITY));
}

// A value just inside a finite bound (the bound when closed).
std::string inside(double bound, bool open, double inward, bool integer) {
  if (integer) return std::to_string(static_cast<long>(open ? bound + inward : bound));
  return ParamSet::value_text(open ? std::nextafter(bound, inward * INFINITY) : bound);
}

std::vector<Case> refused_cases(const ParamSet::Spec& s) {
  const bool integer = s.value.index() == 1;
  std::vector<Case> v;
  if (s.value.index() <= 1) {
    const Range& r = *s.constraint.range;
    v.push_back({"below range", beyond(r.lo, r.lo_open, -1.0, integer)});
    v.push_back({"above range", beyond(r.hi, r.hi_open, +1.0, integer)});
    v.push_back({"NaN", "nan"});
    v.push_back({"wrong type", integer ? "2.5" : "fast"});
    v.push_back({"wrong type (TOML)", "\"fast\"", true});
  } else if (s.value.index() == 2) {
    v.push_back({"NaN", "nan"});
    v.push_back({"wrong type", "maybe"});
    v.push_back({"wrong type (TOML)", "1", true});
  } else {
    v.push_back({"NaN", "nan"});
    v.push_back({"not a choice", "no_such_choice"});
    v.push_back({"wrong type (TOML)", "1.5", true});
  }
  return v;
}

}  // namespace

TEST(DeclaredParams, EveryParameterRefusesBadValuesAndNamesItself) {
  long checked = 0;
  for (const auto& problem : all_problems()) {
    const ParamSet declared = problem_params(problem);
    ASSERT_NO_THROW(declared.validate()) << problem.name << ": the defaults must be valid";
    for (const auto& [key, spec] : declared.specs()) {
      for (const Case& c : refused_cases(spec)) {
        const std::string err = error_of(declared, key, c);
        EXPECT_NE(err.find("parameter '" + key + "'"), std::string::npos)
            << problem.name << "/" << key << " " << c.what << " (" << c.value << "): got \"" << err << "\"";
        ++checked;
      }
    }
  }
  // Five problems, about 40 parameters each, 3 to 5 cases per parameter.
  EXPECT_GT(checked, 500);
  std::printf("refused %ld bad values, each naming its parameter\n", checked);
}

TEST(DeclaredParams, TheBoundsThemselvesPass) {
  for (const auto& problem : all_problems()) {
    const ParamSet declared = problem_params(problem);
    for (const auto& [key, spec] : declared.specs()) {
      if (spec.value.index() > 1) continue;
      const Range& r = *spec.constraint.range;
      const bool integer = spec.value.index() == 1;
      for (const auto& [bound, open, inward] : {std::tuple{r.lo, r.lo_open, 1.0}, std::tuple{r.hi, r.hi_open, -1.0}}) {
        if (!std::isfinite(bound)) continue;
        ParamSet p = declared;
        p.set_override(key + "=" + inside(bound, open, inward, integer));
        // Only the parameter's own rule is asked: another one may fail for a value at an edge.
        const std::string extra = spec.constraint.extra ? spec.constraint.extra(p.specs().at(key).value) : "";
        if (!extra.empty()) continue;
        try {
          p.validate();
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()).find("'" + key + "'"), std::string::npos) << problem.name << ": " << e.what();
        }
      }
    }
  }
}

// `aprsph params` shows every key's unit from one table; a key a problem declares without an entry
// there would show "?", so a new parameter cannot land without its unit.
TEST(DeclaredParams, EveryParameterHasAUnit) {
  long checked = 0;
  for (const auto& problem : all_problems()) {
    const ParamSet declared = problem_params(problem);
    for (const auto& [key, spec] : declared.specs()) {
      EXPECT_FALSE(param_unit(key).empty()) << problem.name << ": '" << key << "' has no entry in param_units.cpp";
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}
