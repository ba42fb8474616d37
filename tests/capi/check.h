/*
 * check.h - the checks of the C99 ABI tests (test_capi.c, test_trainer_c.c, test_deploy_c.c, ...).
 *
 * CHECK(cond), CHECK_OK(call) and CHECK_ERROR(call, status, field) count into g_passed and
 * g_failed and print file:line and what failed. CHECK_ERROR also requires dener_last_error()
 * to be non-empty and to name `field` as a whole word ("obs" is not found in "n_obs");
 * CHECK_LIB_ERROR(call, status, last, field) is the same for the last error `last` returns
 * (dener_render_last_error, dener_dds_last_error).
 * Included once per test program (its functions are static).
 */
#ifndef DENER_TESTS_CAPI_CHECK_H
#define DENER_TESTS_CAPI_CHECK_H

#include <stdio.h>
#include <string.h>

#include "dener/dener.h"

static int g_passed = 0;
static int g_failed = 0;

static int check_impl(int ok, const char* what, const char* file, int line) {
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    fprintf(stderr, "%s:%d: FAILED: %s\n", file, line, what);
  }
  return ok;
}

#define CHECK(cond) check_impl((cond) ? 1 : 0, #cond, __FILE__, __LINE__)

static int is_word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/* Does msg mention `field` as a whole word? */
static int names_field(const char* msg, const char* field) {
  const size_t n = strlen(field);
  const char* p = msg;
  while ((p = strstr(p, field)) != NULL) {
    const int starts = (p == msg) || !is_word_char(p[-1]);
    const int ends = !is_word_char(p[n]);
    if (starts && ends) return 1;
    ++p;
  }
  return 0;
}

static int check_ok_impl(dener_status st, const char* what, const char* file, int line) {
  if (st == DENER_OK) {
    ++g_passed;
    return 1;
  }
  ++g_failed;
  fprintf(stderr, "%s:%d: FAILED: %s\n    returned %s (%d): %s\n", file, line, what, dener_status_name(st), (int)st,
          dener_last_error());
  return 0;
}

#define CHECK_OK(call) check_ok_impl((call), #call, __FILE__, __LINE__)

/* The call returned `want`, and the library's last error (read with `last`: dener_last_error,
 * dener_render_last_error or dener_dds_last_error) is non-empty and names `field`. */
typedef const char* (*last_error_fn)(void);

static int check_lib_error_impl(dener_status got, dener_status want, last_error_fn last, const char* field,
                                const char* what, const char* file, int line) {
  const char* msg = last();
  const char* problem = NULL;
  if (got != want)
    problem = "wrong status";
  else if (msg == NULL || msg[0] == '\0')
    problem = "the last error is empty";
  else if (!names_field(msg, field))
    problem = "the last error does not name the field";
  if (problem == NULL) {
    ++g_passed;
    return 1;
  }
  ++g_failed;
  fprintf(stderr, "%s:%d: FAILED: %s\n    %s: got %s (%d), want %s (%d), field \"%s\", message \"%s\"\n", file,
          line, what, problem, dener_status_name(got), (int)got, dener_status_name(want), (int)want, field,
          msg ? msg : "(null)");
  return 0;
}

/* The same for libdener's dener_last_error() (inline: a test of the front ends alone may use
 * only CHECK_LIB_ERROR). */
static inline int check_error_impl(dener_status got, dener_status want, const char* field, const char* what,
                            const char* file, int line) {
  return check_lib_error_impl(got, want, dener_last_error, field, what, file, line);
}

#define CHECK_ERROR(call, code, field) check_error_impl((call), (code), (field), #call, __FILE__, __LINE__)
#define CHECK_LIB_ERROR(call, code, last, field) \
  check_lib_error_impl((call), (code), (last), (field), #call, __FILE__, __LINE__)

#endif /* DENER_TESTS_CAPI_CHECK_H */
