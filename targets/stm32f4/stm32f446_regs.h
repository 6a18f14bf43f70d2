/*
 * STM32F446 peripheral registers used by the board support, written from the reference
 * manual RM0390 (register names as in its "registers" sections, so every bit can be checked
 * against the manual). Only what board.c touches is defined.
 */
#ifndef STM32F446_REGS_H
#define STM32F446_REGS_H

#include "cm_regs.h"

/* ---- RCC, base 0x4002 3800 ----------------------------------------------------------- */
#define RCC_BASE 0x40023800u
#define RCC_CR       CM_REG32(RCC_BASE + 0x00u) /* clock control */
#define RCC_CR_HSION   (1u << 0)
#define RCC_CR_HSIRDY  (1u << 1)
#define RCC_CR_HSEON   (1u << 16)
#define RCC_CR_HSERDY  (1u << 17)
#define RCC_CR_HSEBYP  (1u << 18)  /* HSE from an external clock (ST-LINK MCO), not a crystal */
#define RCC_CR_PLLON   (1u << 24)
#define RCC_CR_PLLRDY  (1u << 25)

#define RCC_PLLCFGR  CM_REG32(RCC_BASE + 0x04u) /* PLL configuration */
#define RCC_PLLCFGR_PLLM_SHIFT 0u   /* [5:0]   VCO input = PLL source / M, 2..63 */
#define RCC_PLLCFGR_PLLN_SHIFT 6u   /* [14:6]  VCO output = VCO input * N, 50..432 */
#define RCC_PLLCFGR_PLLP_SHIFT 16u  /* [17:16] SYSCLK = VCO / P, encoded (P / 2 - 1) */
#define RCC_PLLCFGR_PLLSRC_HSE (1u << 22)
#define RCC_PLLCFGR_PLLQ_SHIFT 24u  /* [27:24] 48 MHz domain = VCO / Q, 2..15 */
#define RCC_PLLCFGR_PLLR_SHIFT 28u  /* [30:28] I2S/SAI/SPDIF = VCO / R, 2..7 */

#define RCC_CFGR     CM_REG32(RCC_BASE + 0x08u) /* clock configuration */
#define RCC_CFGR_SW_MASK    (3u << 0)
#define RCC_CFGR_SW_PLLP    (2u << 0)
#define RCC_CFGR_SWS_MASK   (3u << 2)
#define RCC_CFGR_SWS_PLLP   (2u << 2)
#define RCC_CFGR_HPRE_DIV1  (0u << 4)  /* AHB = SYSCLK */
#define RCC_CFGR_PPRE1_MASK (7u << 10)
#define RCC_CFGR_PPRE1_DIV4 (5u << 10) /* APB1 = AHB / 4 (APB1 limit 45 MHz) */
#define RCC_CFGR_PPRE2_MASK (7u << 13)
#define RCC_CFGR_PPRE2_DIV2 (4u << 13) /* APB2 = AHB / 2 (APB2 limit 90 MHz) */

#define RCC_AHB1ENR  CM_REG32(RCC_BASE + 0x30u) /* */
#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_APB1ENR  CM_REG32(RCC_BASE + 0x40u) /* */
#define RCC_APB1ENR_USART2EN (1u << 17)
#define RCC_APB1ENR_PWREN    (1u << 28)

/* ---- PWR, base 0x4000 7000 ----------------------------------------------------------- */
#define PWR_BASE 0x40007000u
#define PWR_CR       CM_REG32(PWR_BASE + 0x00u) /* power control */
#define PWR_CR_VOS_MASK    (3u << 14)
#define PWR_CR_VOS_SCALE1  (3u << 14) /* needed above 168 MHz (with over-drive) */
#define PWR_CR_ODEN        (1u << 16) /* over-drive enable */
#define PWR_CR_ODSWEN      (1u << 17) /* over-drive switching enable */
#define PWR_CSR      CM_REG32(PWR_BASE + 0x04u) /* power control/status */
#define PWR_CSR_VOSRDY     (1u << 14)
#define PWR_CSR_ODRDY      (1u << 16)
#define PWR_CSR_ODSWRDY    (1u << 17)

/* ---- Flash interface, base 0x4002 3C00 ----------------------------------------------- */
#define FLASH_BASE_REGS 0x40023C00u
#define FLASH_ACR    CM_REG32(FLASH_BASE_REGS + 0x00u) /* access control */
#define FLASH_ACR_LATENCY_MASK 0xFu
#define FLASH_ACR_PRFTEN (1u << 8)   /* prefetch */
#define FLASH_ACR_ICEN   (1u << 9)   /* instruction cache (ART accelerator) */
#define FLASH_ACR_DCEN   (1u << 10)  /* data cache */

/* ---- GPIOA, base 0x4002 0000 --------------------------------------------------------- */
#define GPIOA_BASE 0x40020000u
#define GPIOA_MODER   CM_REG32(GPIOA_BASE + 0x00u) /* 2 bits per pin; 10 = alternate fn */
#define GPIOA_OSPEEDR CM_REG32(GPIOA_BASE + 0x08u) /* 2 bits per pin */
#define GPIOA_PUPDR   CM_REG32(GPIOA_BASE + 0x0Cu) /* 2 bits per pin; 01 = pull-up */
#define GPIOA_AFRL    CM_REG32(GPIOA_BASE + 0x20u) /* 4 bits per pin 0..7 */
#define GPIO_MODE_AF 2u
#define GPIO_PULL_UP 1u
#define GPIO_SPEED_MEDIUM 1u
#define GPIO_AF7_USART2 7u  /* datasheet DS10693, table "Alternate function": PA2/PA3 AF7 */

/* ---- USART2, base 0x4000 4400 -------------------------------------------------------- */
#define USART2_BASE 0x40004400u
#define USART2_SR   CM_REG32(USART2_BASE + 0x00u) /* status */
#define USART_SR_TC   (1u << 6)  /* transmission complete (shift register empty too) */
#define USART_SR_TXE  (1u << 7)  /* data register empty */
#define USART2_DR   CM_REG32(USART2_BASE + 0x04u) /* data */
#define USART2_BRR  CM_REG32(USART2_BASE + 0x08u) /* baud rate */
#define USART2_CR1  CM_REG32(USART2_BASE + 0x0Cu) /* control 1 */
#define USART_CR1_RE  (1u << 2)
#define USART_CR1_TE  (1u << 3)
#define USART_CR1_UE  (1u << 13)

/* ---- Core debug (ARMv7-M ARM, Debug Halting Control and Status) ----------------------------------------------------- */
#define DHCSR CM_REG32(0xE000EDF0u)
#define DHCSR_C_DEBUGEN (1u << 0)

#endif /* STM32F446_REGS_H */
