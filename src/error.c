/* error.c -- status codes and their messages, generated from the one list MRC_STATUS_MAP in the
 * public header, the formatted per-handle last-error messages, the default allocator, and the
 * version queries. This is the only file that knows how codes map to text. */
#include "internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *mrc_version_string(void) {
#define MRC_STR2_(x) #x
#define MRC_STR_(x) MRC_STR2_(x)
  return MRC_STR_(MRC_VERSION_MAJOR) "." MRC_STR_(MRC_VERSION_MINOR) "." MRC_STR_(MRC_VERSION_PATCH);
#undef MRC_STR_
#undef MRC_STR2_
}

int mrc_version_number(void) { return MRC_VERSION_NUMBER; }

int mrc_abi_version(void) { return MRC_ABI_VERSION; }

const char *mrc_strerror(int code) {
  switch (code) {
#define MRC_STATUS_TEXT_(name, value, text)                                                        \
  case value:                                                                                      \
    return text;
    MRC_STATUS_MAP(MRC_STATUS_TEXT_)
#undef MRC_STATUS_TEXT_
  default:
    return "unknown status code";
  }
}

const char *mrc_status_name(int code) {
  switch (code) {
#define MRC_STATUS_NAME_(name, value, text)                                                        \
  case value:                                                                                      \
    return #name;
    MRC_STATUS_MAP(MRC_STATUS_NAME_)
#undef MRC_STATUS_NAME_
  default:
    return NULL;
  }
}

int mrc__fail(char *buf, int code, const char *fmt, ...) {
  if (buf == NULL) return code;
  if (code == MRC_OK) {
    buf[0] = '\0';
    return code;
  }
  {
    const char *head = mrc_strerror(code);
    int used = snprintf(buf, MRC_ERRMSG_CAP, "%s", head);
    if (fmt != NULL && used >= 0 && used < MRC_ERRMSG_CAP - 2) {
      va_list ap;
      buf[used++] = ':';
      buf[used++] = ' ';
      va_start(ap, fmt);
      vsnprintf(buf + used, (size_t)(MRC_ERRMSG_CAP - used), fmt, ap);
      va_end(ap);
    }
  }
  return code;
}

static void *mrc__std_alloc(void *ctx, size_t size) {
  (void)ctx;
  return malloc(size);
}

static void mrc__std_free(void *ctx, void *p) {
  (void)ctx;
  free(p);
}

int mrc__allocator_init(mrc_allocator *dst, const mrc_allocator *src) {
  if (src != NULL && src->alloc != NULL && src->free != NULL) {
    *dst = *src;
    return MRC_OK;
  }
  /* One function without the other would send blocks of one heap to the other's free. */
  if (src != NULL && (src->alloc != NULL || src->free != NULL)) return MRC_ERR_ARG;
  dst->alloc = mrc__std_alloc;
  dst->free = mrc__std_free;
  dst->ctx = NULL;
  return MRC_OK;
}

void *mrc__alloc(const mrc_allocator *a, size_t size) { return a->alloc(a->ctx, size ? size : 1); }

void *mrc__calloc(const mrc_allocator *a, size_t count, size_t size) {
  void *p;
  if (size != 0 && count > (size_t)-1 / size) return NULL;
  p = mrc__alloc(a, count * size);
  if (p != NULL && count * size != 0) memset(p, 0, count * size);
  return p;
}

void mrc__free(const mrc_allocator *a, void *p) {
  if (p != NULL) a->free(a->ctx, p);
}
