/* bench.ld - memory map of the benchmark ELF: an STM32F4-like Cortex-M4F part.
 *
 *   flash 0x08000000, 1 MB: vector table, code, constants (rc_params), .data image
 *   RAM   0x20000000, 128 KB: .data, .bss (rc_state, the host mailbox bench_io),
 *         then the stack (RC_BENCH_STACK bytes) up to _estack, the initial SP
 *
 * Written for smallsize (robot_ctrl/c/target); used with -nostartfiles and startup.c.
 */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

RC_BENCH_STACK = 0x2000;

SECTIONS
{
    .isr_vector : ALIGN(4)
    {
        KEEP(*(.isr_vector))
    } > FLASH

    .text : ALIGN(4)
    {
        *(.text .text.*)
        KEEP(*(.rodata.bench_layout))   /* read by the host only */
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : ALIGN(4)
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > FLASH

    _sidata = LOADADDR(.data);

    .data : ALIGN(4)
    {
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH

    .bss (NOLOAD) : ALIGN(4)
    {
        _sbss = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    .stack (NOLOAD) : ALIGN(8)
    {
        _sstack = .;
        . = . + RC_BENCH_STACK;
        . = ALIGN(8);
        _estack = .;
    } > RAM

    end = _ebss;
}
