/* Minimal Cortex-M start-up for the QEMU mps2 boards: vector table, reset handler that
 * enables the FPU before any floating-point instruction, copies .data, zeroes .bss, runs the static
 * constructors, calls main and reports its status through semihosting SYS_EXIT. No C library start-up
 * (no heap, no stdio): the harness prints through semihost_call (SYS_WRITE0). */
    .syntax unified
    .thumb

    .section .isr_vector, "a", %progbits
    .align 2
    .global __isr_vector
__isr_vector:
    .word __stack_top__          /* initial SP */
    .word Reset_Handler          /* reset */
    .word Fault_Handler          /* NMI */
    .word Fault_Handler          /* HardFault */
    .word Fault_Handler          /* MemManage */
    .word Fault_Handler          /* BusFault */
    .word Fault_Handler          /* UsageFault */
    .word 0, 0, 0, 0             /* reserved */
    .word Fault_Handler          /* SVCall */
    .word Fault_Handler          /* DebugMon */
    .word 0                      /* reserved */
    .word Fault_Handler          /* PendSV */
    .word Fault_Handler          /* SysTick (never enabled: the harness polls the counter) */

    .text
    .thumb_func
    .global Reset_Handler
    .type Reset_Handler, %function
Reset_Handler:
    /* CPACR (0xE000ED88): full access to CP10 and CP11 (bits 20-23), the FPU. */
    ldr r0, =0xE000ED88
    ldr r1, [r0]
    orr r1, r1, #(0xF << 20)
    str r1, [r0]
    dsb
    isb
    /* .data: copy from its load address in the code region to RAM. */
    ldr r0, =__data_load__
    ldr r1, =__data_start__
    ldr r2, =__data_end__
1:  cmp r1, r2
    bhs 2f
    ldr r3, [r0], #4
    str r3, [r1], #4
    b 1b
2:  /* .bss: zero. */
    ldr r1, =__bss_start__
    ldr r2, =__bss_end__
    movs r3, #0
3:  cmp r1, r2
    bhs 4f
    str r3, [r1], #4
    b 3b
4:  /* static constructors */
    ldr r4, =__init_array_start
    ldr r5, =__init_array_end
5:  cmp r4, r5
    bhs 6f
    ldr r0, [r4], #4
    blx r0
    b 5b
6:  bl main
    /* SYS_EXIT: reason ADP_Stopped_ApplicationExit (exit status 0) if main returned 0, else
     * ADP_Stopped_RunTimeErrorUnknown (QEMU exits with status 1). */
    cmp r0, #0
    ite eq
    ldreq r1, =0x20026
    ldrne r1, =0x20023
    movs r0, #0x18
    bkpt 0xAB
7:  b 7b
    .size Reset_Handler, . - Reset_Handler

    .thumb_func
    .type Fault_Handler, %function
Fault_Handler:
    movs r0, #0x04               /* SYS_WRITE0 */
    ldr r1, =fault_msg
    bkpt 0xAB
    movs r0, #0x18               /* SYS_EXIT, failure */
    ldr r1, =0x20023
    bkpt 0xAB
8:  b 8b
    .size Fault_Handler, . - Fault_Handler

/* int semihost_call(int op, const void* arg): the ARM semihosting trap (r0 = op, r1 = argument). */
    .thumb_func
    .global semihost_call
    .type semihost_call, %function
semihost_call:
    bkpt 0xAB
    bx lr
    .size semihost_call, . - semihost_call

    .section .rodata
fault_msg:
    .asciz "FAULT: exception taken (hard fault or unexpected interrupt)\n"
