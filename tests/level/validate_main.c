/* validate_main.c - runs game/cmd_validate.c on its own, so `foldspace validate` is tested even
 * while the foldspace executable cannot be built. */
int fs_cmd_validate(int argc, char **argv);

int main(int argc, char **argv) { return fs_cmd_validate(argc - 1, argv + 1); }
