/* options.c -- the one way every options struct of the interface is initialised and read. An
 * options struct starts with its size (`size_t size`, set by its `*_options_init`) and only ever
 * grows by appending fields. A caller passes the size of the struct as it compiled it: a program
 * built against 1.0 passes 1.0's size, one built against a later header a larger one. Init fills
 * exactly the caller's bytes (the fields this version knows take their defaults, any later ones
 * are zeroed); a read accepts any size from the first version's up, copies the caller's known
 * prefix over this version's defaults, and leaves the fields the caller does not have at their
 * defaults. So a struct only ever grows, and no old program sees MRC_ERR_SIZE. */
#include "internal.h"

#include <string.h>

int mrc__options_init(void *o, size_t size, const void *defaults, size_t full, size_t v1) {
  if (o == NULL) return MRC_ERR_NULL;
  if (size < v1) return MRC_ERR_SIZE;
  memset(o, 0, size);
  memcpy(o, defaults, size < full ? size : full);
  memcpy(o, &size, sizeof size);
  return MRC_OK;
}

int mrc__options_read(void *dst, const void *defaults, size_t full, size_t v1, const void *src, const char *name,
                      char *err) {
  size_t size;
  memcpy(&size, src, sizeof size);
  if (size < v1)
    return mrc__fail(err, MRC_ERR_SIZE, "%s.size = %zu, expected at least %zu (set it with %s_init)", name, size, v1,
                     name);
  memcpy(dst, defaults, full);
  memcpy(dst, src, size < full ? size : full);
  memcpy(dst, &full, sizeof full);
  return MRC_OK;
}
