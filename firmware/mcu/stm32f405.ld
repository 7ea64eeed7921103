/* Linker script for the STM32F405 (QEMU's netduinoplus2 and real boards): the real
 * sizes of the part. QEMU maps 192 KiB of RAM at 0x20000000 (it folds the chip's
 * 64 KiB CCM into main SRAM); the chip has 128 KiB there (112 + 16 KiB) and the CCM at
 * 0x10000000, which QEMU does not model. We use the 128 KiB the chip really has, so an
 * image that passes here fits the board.
 *
 * RAM layout, bottom up: thread stack, .data, .bss, handler stack.
 * - The thread stack (PSP; main() and everything it calls) sits at the bottom, so an
 *   overflow runs below 0x20000000 into unmapped memory and faults instead of silently
 *   corrupting .data/.bss.
 * - Exceptions run on their own small stack (MSP) above .bss, so the fault handler can
 *   still report that overflow (with one shared stack, stacking the exception frame
 *   onto the overflowed stack faults again and the core locks up).
 */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

/* Stacks reserved explicitly; override with -Wl,--defsym=__stack_size=... */
__stack_size = DEFINED(__stack_size) ? __stack_size : 8K;
__handler_stack_size = DEFINED(__handler_stack_size) ? __handler_stack_size : 2K;

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector ORIGIN(FLASH) :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    . = ALIGN(4);
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .rodata :
  {
    . = ALIGN(4);
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: nothing of ours needs them (-fno-exceptions), libgcc may bring a few. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Static constructors, run by the reset handler before main(). */
  .init_array :
  {
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    /* Destructors never run: the firmware does not return from main(). */
    *(.fini_array .fini_array.*)
  } > FLASH

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_bottom = .;
    . = . + __stack_size;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .handler_stack (NOLOAD) :
  {
    . = ALIGN(8);
    __handler_stack_bottom = .;
    . = . + __handler_stack_size;
    . = ALIGN(8);
    __handler_stack_top = .;
  } > RAM

  /* The region sizes, for tools/size-report (one source of truth: this file). */
  __flash_origin = ORIGIN(FLASH);
  __flash_length = LENGTH(FLASH);
  __ram_origin = ORIGIN(RAM);
  __ram_length = LENGTH(RAM);

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) *(.comment) }
}

/* The linker already fails with "region `RAM' overflowed" when stack + .data + .bss do
 * not fit; these say why in the project's words. */
ASSERT(__stack_size >= 2K, "stack reservation below 2 KiB: too small for the controller")
ASSERT(__stack_bottom == ORIGIN(RAM), "the stack must start at the bottom of RAM")
ASSERT(__handler_stack_top <= ORIGIN(RAM) + LENGTH(RAM), "RAM overflow: stacks + .data + .bss exceed 128 KiB")

/* No heap (second line of defence after the -Wl,--wrap guard of firmware/mcu): nothing
 * may define an allocator in the image. */
ASSERT(!DEFINED(malloc) && !DEFINED(_malloc_r) && !DEFINED(_sbrk) && !DEFINED(_sbrk_r),
       "heap allocator linked into a firmware image (malloc/_malloc_r/_sbrk)")
