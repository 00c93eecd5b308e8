/* sections.ld: the output sections shared by every board. A board's memory.ld defines the
 * FLASH and RAM regions and STACK_SIZE, then INCLUDEs this file. The vector table is first
 * in FLASH; the stack is at the top of RAM (full descending). */
ENTRY(Reset_Handler)

SECTIONS
{
    .isr_vector : ALIGN(512)
    {
        KEEP(*(.isr_vector))
    } > FLASH

    .text :
    {
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx :
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > FLASH

    _sidata = LOADADDR(.data);
    .data : ALIGN(4)
    {
        _sdata = .;
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT> FLASH

    /* .bss is NOLOAD in RAM only: otherwise QEMU's ELF loader zero-fills a .bss image in
     * flash and logs "Invalid write" (docs/firmware.md section 4.4). */
    .bss (NOLOAD) : ALIGN(4)
    {
        _sbss = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM AT> RAM

    .stack (NOLOAD) : ALIGN(8)
    {
        . = . + STACK_SIZE;
    } > RAM

    _estack = ORIGIN(RAM) + LENGTH(RAM);
    ASSERT(. <= _estack, "RAM overflow: .data + .bss + stack do not fit")

    /DISCARD/ : { *(.ARM.attributes.discard) }
}
