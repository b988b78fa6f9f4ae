// Status propagation macros; abseil 20220623 ships none.
#ifndef GLEAN_BASE_STATUS_MACROS_H_
#define GLEAN_BASE_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define GLEAN_CONCAT_INNER_(a, b) a##b
#define GLEAN_CONCAT_(a, b) GLEAN_CONCAT_INNER_(a, b)

// Returns from the enclosing function if `expr` (an absl::Status) is not OK.
#define GLEAN_RETURN_IF_ERROR(expr)                \
  do {                                             \
    ::absl::Status glean_status_ = (expr);         \
    if (!glean_status_.ok()) return glean_status_; \
  } while (0)

// Evaluates `rexpr` (an absl::StatusOr<T>); on error returns its status, else moves the value
// into `lhs`, which may be a declaration.
#define GLEAN_ASSIGN_OR_RETURN(lhs, rexpr) \
  GLEAN_ASSIGN_OR_RETURN_IMPL_(GLEAN_CONCAT_(glean_statusor_, __LINE__), lhs, rexpr)

// `statusor` and `lhs` are declarations, which parentheses would break.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define GLEAN_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, rexpr) \
  auto statusor = (rexpr);                                 \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = std::move(statusor).value()
// NOLINTEND(bugprone-macro-parentheses)

#endif  // GLEAN_BASE_STATUS_MACROS_H_
