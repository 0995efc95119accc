/*
 * The geobound command's entry point (main.c has the commands); apart, so that
 * geobound_mpi links the same commands under its own main.
 */
#include "cli.h"

int main(int argc, char **argv)
{
    return cli_main(argc, argv);
}
