/*
 * The production shape of a C control loop with the library (the README's example, and
 * what the flash/RAM figures of figures.sh are measured on): the dual controller in a
 * static, initialised once from the emitted GAINS_CONFIG, updated from the SysTick
 * interrupt at 50 Hz, measurements in and motor efforts out through the board's HAL.
 * hal.c stands in for that HAL here (volatile variables), so the program links and its
 * size is the library's plus a few dozen bytes.
 */
#include "pid_nostd.h"
#include "gains.h"

extern PidTwistF32 read_setpoint(void);        /* e.g. the latest cmd_vel */
extern PidTwistF32 read_encoders(void);        /* measured m/s and rad/s */
extern void write_efforts(PidTwistF32 effort); /* two PWM duty cycles in [-1, 1] */

static DualPidF32 pid; /* zeroed: every call is refused until dual_pid_init */

void SysTick_Handler(void) { /* every GAINS_SAMPLE_TIME_S */
    write_efforts(dual_pid_update(&pid, read_setpoint(), read_encoders()));
}

int main(void) {
    if (dual_pid_init(&pid, &GAINS_CONFIG) != PID_OK) {
        return 1; /* pid_error_message() says which field */
    }
    /* SysTick from a 25 MHz core clock (QEMU's MPS2): reload, then clock + interrupt + on. */
    *(volatile uint32_t *)0xE000E014u = (uint32_t)(25e6f * GAINS_SAMPLE_TIME_S) - 1u;
    *(volatile uint32_t *)0xE000E010u = 7u;
    for (;;) {
        __asm__ volatile("wfi");
    }
}
