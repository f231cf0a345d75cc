/* fs_commands.h - the foldspace subcommands. One X-macro list, so the dispatcher, the help text
 * and the build cannot disagree. Each command is `int fs_cmd_NAME(int argc, char **argv)` with
 * argv[0] = NAME; it prints its own --help and returns the process exit code. */
#ifndef FS_COMMANDS_H
#define FS_COMMANDS_H

#define FS_COMMAND_LIST(X)                                                                            \
    X(render, "render a level to a PNG (GPU tracer by default; --backend ref for the CPU reference)") \
    X(validate, "check a level file and print every problem with its location")                       \
    X(bench, "time the GPU tracer and the CPU reference on a level")                                  \
    X(concat, "compute the polytopes' poses in R^n (paper Section 5)")                                \
    X(path, "plan a path between two points with A* or Dijkstra")                                     \
    X(play, "walk through a level in a window (or replay an input script headless)")                  \
    X(import, "make a level from a glTF scene (rooms, doors, objects, lights by node names)")

#define FS_DECLARE_COMMAND(name, help) int fs_cmd_##name(int argc, char **argv);
FS_COMMAND_LIST(FS_DECLARE_COMMAND)
#undef FS_DECLARE_COMMAND

#endif
