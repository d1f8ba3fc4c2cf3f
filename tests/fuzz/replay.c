/* replay.c -- the plain driver of a fuzz harness: a main() that feeds every file named on the
 * command line (a folder stands for the files in it) to LLVMFuzzerTestOneInput, built with the
 * normal compiler and no libFuzzer. ctest runs it over the seed corpus and the regression inputs,
 * so every input that ever found a defect is replayed on every build; an oracle that fails aborts
 * the program and fails the test. */
#define _POSIX_C_SOURCE 200809L /* opendir, stat */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int replay_file(const char *path) {
  FILE *f = fopen(path, "rb");
  uint8_t *buf;
  long n;
  size_t got;
  if (f == NULL) {
    fprintf(stderr, "replay: cannot open %s\n", path);
    return 1;
  }
  if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
    fclose(f);
    fprintf(stderr, "replay: cannot size %s\n", path);
    return 1;
  }
  buf = (uint8_t *)malloc((size_t)n + 1);
  if (buf == NULL) {
    fclose(f);
    return 1;
  }
  got = fread(buf, 1, (size_t)n, f);
  fclose(f);
  if (got != (size_t)n) {
    free(buf);
    fprintf(stderr, "replay: short read on %s\n", path);
    return 1;
  }
  fprintf(stderr, "replay: %s (%ld bytes)\n", path, n);
  (void)LLVMFuzzerTestOneInput(buf, got);
  free(buf);
  return 0;
}

/* Files of a folder in name order, so that a run is reproducible. */
static int cmp_names(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

static int replay_dir(const char *dir, size_t *count) {
  DIR *d = opendir(dir);
  struct dirent *e;
  char **names = NULL;
  size_t n = 0, cap = 0, i;
  int bad = 0;
  if (d == NULL) {
    fprintf(stderr, "replay: cannot open folder %s\n", dir);
    return 1;
  }
  while ((e = readdir(d)) != NULL) {
    if (e->d_name[0] == '.') continue;
    if (n == cap) {
      char **grown = (char **)realloc(names, (cap = cap ? 2 * cap : 64) * sizeof *names);
      if (grown == NULL) break;
      names = grown;
    }
    names[n] = (char *)malloc(strlen(dir) + strlen(e->d_name) + 2);
    if (names[n] == NULL) break;
    sprintf(names[n], "%s/%s", dir, e->d_name);
    n++;
  }
  closedir(d);
  if (n > 0) qsort(names, n, sizeof *names, cmp_names);
  for (i = 0; i < n; i++) {
    struct stat st;
    if (stat(names[i], &st) == 0 && S_ISREG(st.st_mode)) {
      bad |= replay_file(names[i]);
      ++*count;
    }
    free(names[i]);
  }
  free(names);
  return bad;
}

int main(int argc, char **argv) {
  size_t count = 0;
  int i, bad = 0;
  for (i = 1; i < argc; i++) {
    struct stat st;
    if (stat(argv[i], &st) != 0) {
      fprintf(stderr, "replay: %s does not exist\n", argv[i]);
      bad = 1;
    } else if (S_ISDIR(st.st_mode)) {
      bad |= replay_dir(argv[i], &count);
    } else {
      bad |= replay_file(argv[i]);
      count++;
    }
  }
  fprintf(stderr, "replay: %zu inputs, %s\n", count, bad ? "some could not be read" : "all passed");
  return bad;
}
