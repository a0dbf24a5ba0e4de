# Embodiment-cue vocabulary (paper section 3.3, Table 1). The dialogue model emits `<motion:CUE>` before
# its reply; `speak` routes to ROSCO co-speech generation, every other cue to the validated behavior library.
cues:
  vocabulary:
    - {name: speak,      route: rosco,    role: General verbal response}
    - {name: greeting,   route: behavior, role: Greeting or positive social opening}
    - {name: wave,       route: behavior, role: Greeting or positive social opening}
    - {name: listen,     route: behavior, role: Turn yielding or invitation to elaborate}
    - {name: confused,   route: behavior, role: "Uncertainty, misunderstanding, or failed understanding"}
    - {name: apologize,  route: behavior, role: Conversational repair or explicit apology}
    - {name: idle,       route: behavior, role: Neutral hold or fallback}
    - {name: nod,        route: behavior, role: Agreement or acknowledgement}
    - {name: shake_head, route: behavior, role: Disagreement or negation}
    - {name: think,      route: behavior, role: Deliberation before answering}
    - {name: celebrate,  route: behavior, role: Shared joy or congratulation}
  # Deterministic fallbacks when the cue is missing or malformed (paper section 3.3).
  fallback_nonempty: speak
  fallback_empty: idle
  # Dialogue-act cue prior (services/cortex/cue_prior.py): the cues a reply to each act may open with.
  prior: auto                  # on for the embedded llama_cpp model
  prior_acts:
    greeting: [greeting, wave]
    thanks: [celebrate, nod, speak]
    objection: [apologize, confused, speak]
    question: [speak]
