#pragma once
/// @file eval_json.hpp
/// The JSON documents of the evaluation: eval.json (docs/evaluation.md) and one query's answer (the `queries`
/// element of eval.json, and `radiomap query --json`).
#include <string>

#include "radiomap/eval/eval.hpp"

namespace radiomap::eval {

/// The eval.json document of an evaluation.
std::string eval_to_json(const EvalResult& r);

/// One query as the JSON object of eval.json's "queries" element, without the ground-truth fields (the CLI's
/// `radiomap query --json`). `indent` < 0: compact.
std::string query_to_json(const reloc::QueryResult& r, int indent = 2);

}  // namespace radiomap::eval
