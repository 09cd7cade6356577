/* src/cli/main.c: trackdem entry point. */
#include "cli.h"

int main(int argc, char **argv) { return cli_main(argc, argv); }
