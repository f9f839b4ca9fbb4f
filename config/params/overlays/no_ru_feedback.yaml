# Twitch study (docs/twitch-study.md): attached motors no longer hold their regulatory
# units in A; A stays at its resting value (Tn_tot Na / N_sites).
name: no_ru_feedback
description: "A held at its resting value: no motor feedback on the regulatory units."
set:
  ru_feedback: false
