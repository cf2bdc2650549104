/*
 * Pin map of the ARREST TrackBot controller (mbed NXP LPC1768, Table I). The only place a pin
 * name appears: change the wiring here.
 *
 *   Radio MCU (OpenMote UART0, 115200 8N1)  p9 = TX (to OpenMote RX), p10 = RX (from its TX)
 *   EasyDriver (A3967) + Nema 17            p5 = STEP, p6 = DIR, p7 = ENABLE (active low)
 *                                           MS1 and MS2 wired to GND: one STEP = one full
 *                                           1.8 degree step (ARREST_SWEEP_BINS = 200)
 *   L298N, left side (OUT1/OUT2)            p21 = ENA (PWM), p15 = IN1, p16 = IN2
 *   L298N, right side (OUT3/OUT4)           p22 = ENB (PWM), p17 = IN3, p18 = IN4
 *   HC-SR04 (front bumper, 5 V)             p11 = TRIG, p12 = ECHO (the LPC1768's pins are
 *                                           5 V tolerant; ECHO must be on port 0 or 2 for
 *                                           InterruptIn: p12 is P0.17)
 *   Antenna index (home) sensor (optional)  p8 = OUT (P0.6, InterruptIn: port 0), active low
 *                                           with the internal pull-up (a Hall switch such as
 *                                           the A3144 or an open-collector slot sensor) unless
 *                                           index-active-high; the mark straight ahead
 *   Console (decisions, counters)           USBTX/USBRX (the mbed's USB serial, 115200)
 *   LEDs                                    LED1 heartbeat, LED2 RSSI record, LED3 motors on,
 *                                           LED4 obstacle stop
 *
 * Grounds of the OpenMote, the EasyDriver, the L298N and the HC-SR04 must be common.
 */
#ifndef ARREST_CONTROLLER_PINS_H
#define ARREST_CONTROLLER_PINS_H

#include "PinNames.h"

#define PIN_RADIO_TX p9
#define PIN_RADIO_RX p10

#define PIN_STEPPER_STEP p5
#define PIN_STEPPER_DIR p6
#define PIN_STEPPER_EN_N p7

#define PIN_MOTOR_L_PWM p21
#define PIN_MOTOR_L_IN1 p15
#define PIN_MOTOR_L_IN2 p16
#define PIN_MOTOR_R_PWM p22
#define PIN_MOTOR_R_IN3 p17
#define PIN_MOTOR_R_IN4 p18

#define PIN_SONAR_TRIG p11
#define PIN_SONAR_ECHO p12

#define PIN_INDEX p8

#define PIN_LED_HEARTBEAT LED1
#define PIN_LED_RSSI LED2
#define PIN_LED_MOTORS LED3
#define PIN_LED_OBSTACLE LED4

#endif /* ARREST_CONTROLLER_PINS_H */
