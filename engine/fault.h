/* Fault injection for the kill tests: TUMBLER_FAULT=NAME[:K] makes the K-th
 * (default first) passage through the point NAME kill the process with
 * SIGKILL, as a power cut would. TUMBLER_FAULT=NAME:K:stop stops it there
 * instead (SIGSTOP), so that a test can e.g. fill the disk at exactly that
 * stage and then let it go on (SIGCONT), without any timing. Without the variable a point costs one
 * getenv at the first call. Points are named after the write stage they
 * interrupt (docs/faults.md lists them). */
#ifndef TB_FAULT_H
#define TB_FAULT_H

void tb_fault_point(const char *name);

/* TUMBLER_FAULT=NAME:K:corrupt: 1 at the K-th passage of NAME (the caller
 * then damages what it is about to write, to test the read-back check). */
int tb_fault_corrupt(const char *name);

#endif
