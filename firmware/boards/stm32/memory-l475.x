/* STM32L475VG: 1 MiB flash at 0x08000000, 96 KiB SRAM1 at 0x20000000 for data and the stack.
   SRAM2 (32 KiB at 0x10000000, parity-checked, not contiguous with SRAM1) is not used. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 96K
}
