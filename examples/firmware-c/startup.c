/*
 * Cortex-M4F start-up for the QEMU proof (mps2-an386): the vector table, then a reset
 * handler that copies .data, zeroes .bss, turns the FPU on (the library is hard-float),
 * opens newlib's semihosting stdio and runs main. The exit status goes back to QEMU with
 * a semihosting SYS_EXIT: QEMU exits 0 for ADP_Stopped_ApplicationExit, 1 otherwise.
 */
#include <stdint.h>
#include <stdio.h>

extern int main(void);
extern void initialise_monitor_handles(void); /* newlib's librdimon */

/* From link.ld. */
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;

#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUN_TIME_ERROR 0x20023u
#define SYS_EXIT 0x18u

static void __attribute__((noreturn)) semihosting_exit(int status) {
    register uint32_t op __asm__("r0") = SYS_EXIT;
    register uint32_t reason __asm__("r1") =
        status == 0 ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUN_TIME_ERROR;
    __asm__ volatile("bkpt 0xab" : : "r"(op), "r"(reason) : "memory");
    for (;;) {
        __asm__ volatile("wfi");
    }
}

void Reset_Handler(void) {
    for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0;
    }
    /* CPACR: full access to CP10 and CP11 (the FPU) before any float instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    initialise_monitor_handles();
    int status = main();
    fflush(stdout);
    fflush(stderr);
    semihosting_exit(status);
}

static void Fault_Handler(void) {
    semihosting_exit(1);
}

/* The periodic interrupt of control_loop.c; the proof (main.c) has none. */
void SysTick_Handler(void) __attribute__((weak, alias("Fault_Handler")));

/* Initial stack pointer, reset, then the 14 system exceptions (all faults end the run). */
__attribute__((section(".vectors"), used)) static const void *const vectors[16] = {
    &_estack,       Reset_Handler,  Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler,  0,              0,             0,             0,             Fault_Handler,
    Fault_Handler,  0,              Fault_Handler, SysTick_Handler,
};
