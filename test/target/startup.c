/*
 * Bare-metal start-up for the QEMU mps2-an385 (Cortex-M3) test image: the vector table at address
 * 0, a reset handler that copies .data from its load address and zeroes .bss (newlib's rdimon
 * start-up code does not copy .data), semihosting set-up, and an exit that carries a status code
 * through SYS_EXIT_EXTENDED (QEMU's exit code is then the program's).
 */
#include <stdint.h>

extern uint32_t _sidata; /* load address of .data (linker script) */
extern uint32_t _sdata;
extern uint32_t _edata;
extern uint32_t _sbss;
extern uint32_t _ebss;
extern uint32_t _estack;

extern void initialise_monitor_handles(void);
int main(void);
void target_exit(int code) __attribute__((noreturn));

/* With -nostartfiles nothing defines these; newlib's init/fini arrays refer to them. */
void _init(void);
void _fini(void);
void _init(void)
{
}
void _fini(void)
{
}

void target_exit(int code)
{
    /* ARM semihosting SYS_EXIT_EXTENDED (0x20): r1 -> { reason, status } */
    static volatile uint32_t block[2];
    block[0] = 0x20026u; /* ADP_Stopped_ApplicationExit */
    block[1] = (uint32_t)code;
    {
        register uint32_t r0 __asm__("r0") = 0x20u;
        register volatile uint32_t *r1 __asm__("r1") = block;
        __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    }
    for (;;) {
    }
}

void Reset_Handler(void);
void Fault_Handler(void);

void Reset_Handler(void)
{
    uint32_t *src = &_sidata;
    uint32_t *dst = &_sdata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss; dst++) {
        *dst = 0;
    }
    initialise_monitor_handles();
    target_exit(main());
}

/* Any fault or unexpected interrupt ends the test with a distinct code. */
void Fault_Handler(void)
{
    target_exit(120);
}

typedef void (*vector_t)(void);

__attribute__((section(".isr_vector"), used)) static const vector_t vectors[16] = {
    (vector_t)(uintptr_t)&_estack, /* initial stack pointer */
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage */
    Fault_Handler, /* BusFault */
    Fault_Handler, /* UsageFault */
    0, 0, 0, 0,
    Fault_Handler, /* SVCall */
    Fault_Handler, /* DebugMonitor */
    0,
    Fault_Handler, /* PendSV */
    Fault_Handler, /* SysTick (never enabled as an interrupt) */
};
