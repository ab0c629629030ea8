/* One map for the three QEMU boards: lm3s6965evb has 256 KiB flash at 0 and
   64 KiB SRAM at 0x20000000; mps2-an386/an500 have 4 MiB at each address. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
