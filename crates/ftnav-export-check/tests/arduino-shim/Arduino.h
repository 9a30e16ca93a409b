/* A minimal stand-in for the Arduino core's Arduino.h: declarations of the few functions
   and constants ftnav_robot.ino uses, so that the sketch can be compiled for the
   ATmega328P without the Arduino core (tests only; the signatures are the core's). */
#ifndef ARDUINO_SHIM_H
#define ARDUINO_SHIM_H

#include <math.h>
#include <stdint.h>

#define HIGH 0x1
#define LOW 0x0
#define INPUT 0x0
#define OUTPUT 0x1

#define A0 14
#define A1 15
#define A2 16
#define A3 17

void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);
void analogWrite(uint8_t pin, int val);
unsigned long pulseIn(uint8_t pin, uint8_t state, unsigned long timeout);
unsigned long millis(void);
void delay(unsigned long ms);
void delayMicroseconds(unsigned int us);

#endif
