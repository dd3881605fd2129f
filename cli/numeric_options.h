#pragma once
// Validators for the numeric options of every subcommand. They read the option's text
// themselves, strictly, before CLI11 converts it: CLI11 takes "nan" and "inf" as doubles,
// "1e400" as infinity and an empty string as 0. A refused value is a usage error (exit 2)
// naming the option, raised while parsing, before any model or data is loaded.
#include <cstdint>
#include <limits>

#include <CLI/CLI.hpp>

namespace emotune::cli {

// --happiness of edit and batch: the change the editor is made for, in cluster standard
// deviations (beyond it faces turn into caricatures).
constexpr double kMaxHappinessChange = 3.0;
// --jobs: threads; more than this is a typing mistake, not a machine.
constexpr int kMaxJobs = 1024;

// A finite decimal number in [low, high]: not empty, not nan, not inf, not out of the
// double range, nothing after the number. With `infinity_allowed`, "inf" (and "+inf")
// is taken as well, for options where it has a documented meaning.
CLI::Validator number_in(double low, double high, bool infinity_allowed = false);

// A whole decimal number in [low, high] (no exponent, no fraction, nothing after it).
CLI::Validator integer_in(std::int64_t low, std::int64_t high);

// The same for unsigned options whose range reaches past int64 (seeds).
CLI::Validator unsigned_integer();

}  // namespace emotune::cli
