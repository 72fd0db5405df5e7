/* Subcommands of rsp-precompute (each returns the process exit status:
 * 0 ok, 1 runtime failure, CLI_EXIT_USAGE for bad arguments). argv[0] is
 * the subcommand name. */
#ifndef RSP_PRECOMPUTE_COMMANDS_H
#define RSP_PRECOMPUTE_COMMANDS_H

int cmd_ik(int argc, char **argv);        /* cmd_ik.c: IK lookup table of one family */
int cmd_verify(int argc, char **argv);    /* cmd_verify.c: validate + summarise a table */
int cmd_workspace(int argc, char **argv); /* cmd_workspace.c (workspace analysis) */
int cmd_vi(int argc, char **argv);        /* cmd_vi.c: value-iteration tables of the crawl */
int cmd_shapes(int argc, char **argv);    /* cmd_shapes.c: fastest two-at-a-time shapes per limit */

#endif
