/* BBC micro:bit, QEMU -machine microbit (nRF51822, Cortex-M0): 256 KiB flash at 0x0,
   16 KiB RAM at 0x2000_0000. Used by the `board-microbit` feature (thumbv6m-none-eabi). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
