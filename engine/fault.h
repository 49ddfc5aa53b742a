/* Fault injection for the kill tests: TUMBLER_FAULT=NAME[:K] makes the K-th
 * (default first) passage through the point NAME kill the process with
 * SIGKILL, as a power cut would. Without the variable a point costs one
 * getenv at the first call. Points are named after the write stage they
 * interrupt (docs/faults.md lists them). */
#ifndef TB_FAULT_H
#define TB_FAULT_H

void tb_fault_point(const char *name);

#endif
