/* startup.c - vector table and reset handler of the benchmark ELF (bench.ld).
 *
 * Reset: enable the FPU (CPACR: CP10 and CP11 full access), set FPSCR to the IEEE
 * defaults the host also runs with (round to nearest, no flush-to-zero, no default
 * NaN: FPSCR = 0), copy .data from flash, zero .bss, call main. Every exception
 * handler is a stop loop: the benchmark takes no interrupts.
 */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);
void rc_fault_handler(void);

#define RC_SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define RC_CPACR_CP10_CP11_FULL (0xFu << 20)

void rc_fault_handler(void)
{
    for (;;) {
    }
}

void Reset_Handler(void)
{
    volatile uint32_t *dst;
    const volatile uint32_t *src = &_sidata;
    RC_SCB_CPACR |= RC_CPACR_CP10_CP11_FULL;
    __asm volatile("dsb\n\tisb" ::: "memory");
    __asm volatile("vmsr fpscr, %0" : : "r"(0u) : "memory");
    for (dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    (void)main();
    rc_fault_handler();
}

/* Initial SP, reset, then NMI .. SysTick (the 16 ARMv7-M system vectors). */
__attribute__((section(".isr_vector"), used)) const uintptr_t rc_vectors[16] = {
    (uintptr_t)&_estack,
    (uintptr_t)Reset_Handler,
    (uintptr_t)rc_fault_handler, /* NMI */
    (uintptr_t)rc_fault_handler, /* HardFault */
    (uintptr_t)rc_fault_handler, /* MemManage */
    (uintptr_t)rc_fault_handler, /* BusFault */
    (uintptr_t)rc_fault_handler, /* UsageFault */
    0u, 0u, 0u, 0u,
    (uintptr_t)rc_fault_handler, /* SVCall */
    (uintptr_t)rc_fault_handler, /* DebugMonitor */
    0u,
    (uintptr_t)rc_fault_handler, /* PendSV */
    (uintptr_t)rc_fault_handler, /* SysTick */
};
