/* STM32F405RG: 1 MiB flash at 0x08000000 (the boot alias at 0x0 maps it), 128 KiB contiguous
   SRAM1 + SRAM2 at 0x20000000 for data and the stack. The 64 KiB CCM RAM at 0x10000000 is not
   used (no DMA reaches it; nothing here needs it yet). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
