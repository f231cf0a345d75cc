/* main.c - the foldspace executable: a dispatcher over the subcommands in fs_commands.h. */
#include <stdio.h>
#include <string.h>

#include "fs_commands.h"

typedef struct fs_command {
    const char *name;
    const char *help;
    int (*run)(int argc, char **argv);
} fs_command;

#define FS_COMMAND_ENTRY(name, help) { #name, help, fs_cmd_##name },
static const fs_command fs_commands[] = { FS_COMMAND_LIST(FS_COMMAND_ENTRY) };
#undef FS_COMMAND_ENTRY

static void usage(FILE *out)
{
    fprintf(out, "usage: foldspace SUBCOMMAND [options]   (foldspace SUBCOMMAND --help for its options)\n\n"
                 "foldspace renders and simulates non-Euclidean worlds made of convex polytopes glued at doors.\n\n"
                 "subcommands:\n");
    for (size_t i = 0; i < sizeof fs_commands / sizeof fs_commands[0]; i++)
        fprintf(out, "  %-10s %s\n", fs_commands[i].name, fs_commands[i].help);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    for (size_t i = 0; i < sizeof fs_commands / sizeof fs_commands[0]; i++)
        if (strcmp(argv[1], fs_commands[i].name) == 0) return fs_commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "foldspace: unknown subcommand \"%s\"\n\n", argv[1]);
    usage(stderr);
    return 2;
}
