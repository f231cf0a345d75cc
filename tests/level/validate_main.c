/* validate_main.c - runs game/cmd_validate.c on its own, so `foldspace validate` is tested even
 * while the foldspace executable cannot be built. */
#include "fs_commands.h"

int main(int argc, char **argv) { return fs_cmd_validate(argc - 1, argv + 1); }
