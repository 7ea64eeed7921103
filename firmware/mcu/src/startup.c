/* Startup for the STM32F405 (Cortex-M4F): vector table and reset handler.
 *
 * Reset order: enable the FPU (before ANY float instruction: the compiler may use FP
 * registers even for plain copies under -mfloat-abi=hard), move thread mode onto the
 * process stack (PSP = the thread stack; MSP stays on the handler stack, see
 * stm32f405.ld for why), copy .data from flash, zero
 * .bss, paint the stack for the high-water mark, run static constructors, call main(),
 * exit through semihosting with main's status. Written in C because C++ forbids calling
 * main(). */
#include <stdint.h>

/* Linker script symbols (stm32f405.ld). */
extern uint32_t __stack_bottom;
extern uint32_t __stack_top;
extern uint32_t __handler_stack_top;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern const uint32_t __data_load;
extern uint32_t __bss_start;
extern uint32_t __bss_end;
typedef void (*init_fn)(void);
extern const init_fn __preinit_array_start[];
extern const init_fn __preinit_array_end[];
extern const init_fn __init_array_start[];
extern const init_fn __init_array_end[];

int main(void);
/* C++ side (src/runtime.cpp). */
void repetita_mcu_exit(int status) __attribute__((noreturn));
void repetita_mcu_fault(const uint32_t* frame, uint32_t exc_return) __attribute__((noreturn));

/* Every word of the stack gets this at reset; see repetita::mcu::stack_usage(). */
const uint32_t repetita_mcu_stack_paint = 0x5AC4C0DEu;

void Reset_Handler(void) __attribute__((naked, noreturn));
void repetita_mcu_reset_c(void) __attribute__((noreturn, used));
void Default_Handler(void) __attribute__((naked));

#define WEAK_ALIAS __attribute__((weak, alias("Default_Handler")))
void NMI_Handler(void) WEAK_ALIAS;
void HardFault_Handler(void) WEAK_ALIAS;
void MemManage_Handler(void) WEAK_ALIAS;
void BusFault_Handler(void) WEAK_ALIAS;
void UsageFault_Handler(void) WEAK_ALIAS;
void SVC_Handler(void) WEAK_ALIAS;
void DebugMon_Handler(void) WEAK_ALIAS;
void PendSV_Handler(void) WEAK_ALIAS;
void SysTick_Handler(void) WEAK_ALIAS;

/* 16 core exceptions and the STM32F405's 82 interrupts (RM0090, Table 61: WWDG .. FPU).
 * Every interrupt goes to Default_Handler: nothing here enables one, so any that fires
 * is a bug and is reported, not ignored. */
#define N_IRQ 82
struct vector_table {
  void* initial_sp;
  void (*core[15])(void);
  void (*irq[N_IRQ])(void);
};

#define D Default_Handler
#define D10 D, D, D, D, D, D, D, D, D, D
__attribute__((section(".isr_vector"), used))
const struct vector_table repetita_mcu_vectors = {
  &__handler_stack_top, /* MSP: exceptions; Reset_Handler moves the thread to PSP */
  {
    Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler,
    UsageFault_Handler, 0, 0, 0, 0, SVC_Handler, DebugMon_Handler, 0, PendSV_Handler,
    SysTick_Handler,
  },
  {D10, D10, D10, D10, D10, D10, D10, D10, D, D}, /* 82 */
};
#undef D10
#undef D

void Reset_Handler(void) {
  /* CPACR (0xE000ED88): full access to CP10 and CP11, i.e. the FPU; then barriers so the
   * next instruction sees it. Only then may compiled code run. */
  __asm__ volatile(
      "ldr r0, =0xE000ED88\n\t"
      "ldr r1, [r0]\n\t"
      "orr r1, r1, #(0xF << 20)\n\t"
      "str r1, [r0]\n\t"
      "dsb\n\t"
      "isb\n\t"
      /* PSP = top of the thread stack; CONTROL.SPSEL = 1 (thread mode uses PSP). */
      "ldr r0, =__stack_top\n\t"
      "msr psp, r0\n\t"
      "movs r0, #2\n\t"
      "msr control, r0\n\t"
      "isb\n\t"
      "b repetita_mcu_reset_c\n\t"
      ".ltorg");
}

void repetita_mcu_reset_c(void) {
  /* volatile pointers: keep the compiler from turning these loops into memcpy/memset
   * calls before the C library's data exist. */
  const volatile uint32_t* src = &__data_load;
  for (volatile uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (volatile uint32_t* p = &__bss_start; p < &__bss_end;) *p++ = 0u;

  /* Paint the stack below the current frame (64 bytes of margin for it). */
  uint32_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (volatile uint32_t* p = &__stack_bottom; (uint32_t)(uintptr_t)p < sp - 64u;) *p++ = repetita_mcu_stack_paint;

  /* Vectors at our table (the chip aliases flash to 0 anyway; a bootloader may not). */
  *(volatile uint32_t*)0xE000ED08u = (uint32_t)(uintptr_t)&repetita_mcu_vectors;
  /* Usage faults on divide by zero; unaligned accesses stay allowed (Eigen, memcpy). */
  *(volatile uint32_t*)0xE000ED14u |= (1u << 4);

  for (const init_fn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (const init_fn* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  repetita_mcu_exit(main());
}

/* Every fault and unexpected exception: pass the stacked frame (MSP or PSP, per
 * EXC_RETURN bit 2) to the C++ reporter, which prints it and exits with kExitFault. */
void Default_Handler(void) {
  __asm__ volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "mov r1, lr\n\t"
      "b repetita_mcu_fault");
}
