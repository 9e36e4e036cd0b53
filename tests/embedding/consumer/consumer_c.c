/* The same from C: consumer_c MAP.eodm X Y Z prints the distance. */
#include <stdio.h>
#include <stdlib.h>

#include "eodm/eodm.h"

int main(int argc, char** argv) {
  if (argc != 5) return 2;
  eodm_map* map = NULL;
  if (eodm_open(argv[1], EODM_VERIFY_HEADER, &map) != EODM_OK) {
    fprintf(stderr, "%s\n", eodm_last_error());
    return 1;
  }
  const double p[3] = {atof(argv[2]), atof(argv[3]), atof(argv[4])};
  printf("distance %.17g\n", eodm_distance(map, p));
  eodm_close(map);
  return 0;
}
