/* play_driver.c - runs `foldspace play` (fs_cmd_play) for the tests until the lead's executable has it. */
int fs_cmd_play(int argc, char **argv);
int main(int argc, char **argv)
{
    argv[0] = "play";
    return fs_cmd_play(argc, argv);
}
