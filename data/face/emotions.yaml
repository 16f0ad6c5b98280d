# The seven emotion prototypes (EMFACS), as FACS strings. Intensity scales every AU's intensity.
happiness: "6+12"
sadness: "1+4+15"
surprise: "1+2+5B+26"
fear: "1+2+4+5+7+20+26"
anger: "4+5+7+23"
disgust: "9+15+16"
contempt: "R12A+R14A"
