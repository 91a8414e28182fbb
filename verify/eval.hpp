// `hhc-verify eval KERNEL --input FILE.json`: the JSON reader and the kernel evaluation, as a function of
// the file's text so that tests/test_verify_eval_fuzz.cpp can fuzz it in-process (docs/fuzzing.md).
#pragma once

#include <string>

namespace hhc::verify {

struct EvalOutcome {
  int exit_code = 1;   // 0 evaluated (output holds the JSON), 2 bad input (error names the file and the key)
  std::string output;  // the result JSON (exit 0 only), with its final newline
  std::string error;   // the message for stderr (exit 2 only), without "hhc-verify: error: "
};

// Evaluates `kernel` at the named inputs of `text` (the content of `file`, named in every message).
// Accepted: a JSON object {"name": number, ...} or {"inputs": {...}} with exactly the kernel's inputs,
// every one a finite number. Refused (exit 2): an unknown kernel, malformed JSON, a number that does not
// fit a double, a duplicate key at any level, a key that is not an input (at either level), a missing
// input, a value that is not a number, and inputs for which an output or a Jacobian entry is not finite.
EvalOutcome eval_kernel_json(const std::string& kernel, const std::string& file, const std::string& text);

}  // namespace hhc::verify
