/* Arm MPS2+ AN386 (Cortex-M4F), as emulated by QEMU's mps2-an386: 4 MiB SSRAM1 at 0x0 holds
   the code (QEMU loads the ELF there and boots from the vector table at 0x0), 4 MiB SSRAM2/3
   at 0x20000000 the data and the stack. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
