/* A minimal start for QEMU's mps2-an386 (Cortex-M4F): the vector table at address 0, the FPU
 * enabled (the hard-float code uses it from the first instruction of newlib's start), then
 * newlib's _start (rdimon-crt0: .bss zeroed, semihosting opened, argv read, main, exit).
 * A fault ends the run through semihosting with a run-time error, so QEMU exits instead of hanging. */
  .syntax unified
  .cpu cortex-m4
  .thumb

  .section .vectors, "a"
  .word __stack                 /* initial SP: the top of RAM (mps2_an386.ld) */
  .word Reset_Handler
  .rept 13
  .word Fault_Handler           /* NMI, HardFault, MemManage, BusFault, UsageFault, reserved, SVC ... */
  .endr
  .word SysTick_Handler         /* exception 15 */

  .text
  .thumb_func
  .global Reset_Handler
Reset_Handler:
  ldr r0, =0xE000ED88           /* CPACR: full access to CP10 and CP11 (the FPU) */
  ldr r1, [r0]
  orr r1, r1, #(0xF << 20)
  str r1, [r0]
  dsb
  isb
  b _start

  .thumb_func
  .global Fault_Handler
Fault_Handler:
  movs r0, #0x18                /* SYS_EXIT */
  ldr r1, =0x20023              /* ADP_Stopped_RunTimeErrorUnknown: QEMU exits with status 1 */
  bkpt 0xab
  b .

  .weak SysTick_Handler
  .thumb_set SysTick_Handler, Fault_Handler
