/* A stand-in for the board's HAL for control_loop.c: volatile variables, so the compiler
   keeps every read and write, and a stand-in GAINS_PLANT user. */
#include "pid_nostd.h"

volatile PidTwistF32 hal_setpoint, hal_measurement, hal_effort;

PidTwistF32 read_setpoint(void) { return hal_setpoint; }
PidTwistF32 read_encoders(void) { return hal_measurement; }
void write_efforts(PidTwistF32 effort) { hal_effort = effort; }
