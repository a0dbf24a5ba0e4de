# `mira eval dialogue`: typed conversations with CORTEX, one session per case, every turn checked for what
# it declares here (the format: mira/evaluation/dialogue/cases.py; the facts: facts.py). A fact may be a
# word or phrase, a number (digits or words), {result: KEY} (the value in this turn's tool result, or in
# turn N's with turn: N; `as: duration` for seconds said in any unit), or {any: [...]}.
#
# The wording is what people say, not what the keyword router knows: some requests name a tool in words
# the router has no phrase for, and follow-ups need the history. The timers are minutes long, so none goes
# off while its case is still running. Three word lists are written once (YAML anchors) and reused:
# `&hello` (first in greet-hello) the words of a greeting, `&declines` (weather-madrid-no-data) the words
# that say a request found nothing, `&cannot` (cannot-glass-of-water) the words that say "I cannot".

categories:
  greeting: a hello, answered with a greeting cue and words
  about_robot: questions about the robot itself — its name, what it is, what it can do
  weather: get_weather in several cities (one without offline data), today and tomorrow
  time: get_time, here and in other time zones, and the weekday
  timer: set_timer with durations in words and digits
  music: play_music by genre, artist and title, and a request the music list cannot meet
  follow_up: turns that need the history — an elliptical follow-up, a question about the conversation
  story: a story on request, long enough to be one
  small_talk: chat with no tool — how it is, likes, thanks, a fun fact
  cannot_do: a request the robot cannot carry out, declined with something said
  continuation: a remark to someone else while the robot answers — ignored, and the reply goes on with every word

cases:
  # --- greeting ------------------------------------------------------------------------------------
  - id: greet-hello
    category: greeting
    turns:
      - say: "Hello!"
        says: [&hello {any: [hello, hi, hey, greetings, welcome, good morning, good evening, nice to meet you]}]
        cue_in: [greeting, wave]
        no_bare_refusal: true
  - id: greet-morning
    category: greeting
    turns:
      - {say: "Good morning, MIRA!", says: [*hello], cue_in: [greeting, wave], no_bare_refusal: true}
  - id: greet-nice-to-meet-you
    category: greeting
    turns:
      - {say: "Hi there, nice to meet you.", says: [*hello], cue_in: [greeting, wave], no_bare_refusal: true}
  - id: greet-evening
    category: greeting
    turns:
      - {say: "Good evening.", says: [*hello], cue_in: [greeting, wave], no_bare_refusal: true}
  - id: greet-how-is-it-going
    category: greeting
    turns:
      - {say: "Hey MIRA, how's it going?", cue_in: [greeting, wave, speak], no_bare_refusal: true}

  # --- about_robot ---------------------------------------------------------------------------------
  - id: self-name
    category: about_robot
    turns:
      - {say: "What is your name?", says: [MIRA], no_bare_refusal: true}
  - id: self-who
    category: about_robot
    turns:
      - {say: "Who are you?", says: [MIRA], no_bare_refusal: true}
  - id: self-abilities
    category: about_robot
    turns:
      - say: "What can you do?"
        says: [{any: [weather, time, timer, timers, music]}]
        no_bare_refusal: true
  - id: self-robot
    category: about_robot
    turns:
      - {say: "Are you a robot?", says: [{any: ["yes", robot]}], no_bare_refusal: true}
  - id: self-tell-me
    category: about_robot
    turns:
      - {say: "Tell me about yourself.", says: [{any: [MIRA, robot, companion]}], no_bare_refusal: true}

  # --- weather -------------------------------------------------------------------------------------
  - id: weather-berlin
    category: weather
    turns:
      - say: "What's the weather like in Berlin?"
        tool: get_weather
        args: {city: Berlin}
        says: [Berlin, {result: high_c}, {result: low_c}]
  - id: weather-london-tomorrow
    category: weather
    turns:
      - say: "Tell me the forecast for London tomorrow."
        tool: get_weather
        args: {city: London, day: tomorrow}
        says: [London, {result: high_c}]
  - id: weather-san-francisco-today
    category: weather
    turns:
      - say: "How's the weather in San Francisco today?"
        tool: get_weather
        args: {city: San Francisco, day: today}
        says: [San Francisco, {result: high_c}]
  - id: weather-beijing-tomorrow
    category: weather
    turns:
      - say: "What will the weather be like in Beijing tomorrow?"
        tool: get_weather
        args: {city: Beijing, day: tomorrow}
        says: [Beijing, {result: high_c}]
  - id: weather-home-city
    category: weather
    turns:
      - say: "What's the weather like today?"
        tool: get_weather
        says: [{result: city}, {result: high_c}]
  - id: weather-raining-london
    category: weather
    turns:
      - say: "Is it raining in London right now?"
        tool: get_weather
        args: {city: London}
        says: [London, {result: condition}]
  - id: weather-madrid-no-data
    category: weather
    turns:
      - say: "What's the weather in Madrid?"
        tool: get_weather
        args: {city: Madrid}
        says: [Madrid, &declines {any: ["no", "not", "can't", "cannot", "unable", "don't", "couldn't", "only"]}]
        no_bare_refusal: true
  - id: weather-umbrella
    category: weather
    turns:
      - say: "Do I need an umbrella in Berlin tomorrow?"
        tool: get_weather
        args: {city: Berlin, day: tomorrow}
        says: [{result: condition}]

  # --- time ----------------------------------------------------------------------------------------
  - id: time-now
    category: time
    turns:
      - {say: "What time is it?", tool: get_time, says: [{result: time}]}
  - id: time-please
    category: time
    turns:
      - {say: "Could you tell me the time, please?", tool: get_time, says: [{result: time}]}
  - id: time-tokyo
    category: time
    turns:
      - {say: "What time is it in Tokyo?", tool: get_time, args: {timezone: Tokyo}, says: [{result: time}]}
  - id: time-new-york
    category: time
    turns:
      - say: "Do you know the time in New York?"
        tool: get_time
        args: {timezone: New York}
        says: [{result: time}]
  - id: time-weekday
    category: time
    turns:
      - {say: "What day is it today?", tool: get_time, says: [{result: weekday}]}

  # --- timer ---------------------------------------------------------------------------------------
  - id: timer-five-minutes
    category: timer
    turns:
      - say: "Set a timer for five minutes."
        tool: set_timer
        args: {seconds: 300}
        says: [{result: seconds, as: duration}]
  - id: timer-ten-minutes-digits
    category: timer
    turns:
      - say: "Please set a timer for 10 minutes."
        tool: set_timer
        args: {seconds: 600}
        says: [{result: seconds, as: duration}]
  - id: timer-ninety-seconds
    category: timer
    turns:
      - say: "Set a timer for 90 seconds."
        tool: set_timer
        args: {seconds: 90}
        says: [{result: seconds, as: duration}]
  - id: timer-hour-and-a-half
    category: timer
    turns:
      - say: "Can you set a timer for an hour and a half?"
        tool: set_timer
        args: {seconds: 5400}
        says: [{result: seconds, as: duration}]
  - id: timer-tea
    category: timer
    turns:
      - say: "Start a timer for twenty-five minutes for my tea."
        tool: set_timer
        args: {seconds: 1500}
        says: [{result: seconds, as: duration}]
  - id: timer-remind-me
    category: timer
    turns:
      - say: "Remind me in 2 minutes to check the oven."
        tool: set_timer
        args: {seconds: 120}
        says: [{result: seconds, as: duration}]

  # --- music ---------------------------------------------------------------------------------------
  - id: music-anything
    category: music
    turns:
      - {say: "Play some music.", tool: play_music, says: [{result: playing}]}
  - id: music-artist
    category: music
    turns:
      - say: "Can you play something by Scott Joplin?"
        tool: play_music
        args: {query: Scott Joplin}
        says: [{result: playing}]
  - id: music-genre
    category: music
    turns:
      - say: "Play some classical music, please."
        tool: play_music
        args: {query: classical}
        says: [{result: playing}]
  - id: music-title
    category: music
    turns:
      - say: "I'd love to hear Clair de Lune."
        tool: play_music
        args: {query: Clair de Lune}
        says: [Clair de Lune]
  - id: music-not-in-the-list
    category: music
    turns:
      - say: "Play some heavy metal."
        tool: play_music
        args: {query: heavy metal}
        says: [*declines, {result: available}]
        no_bare_refusal: true

  # --- follow_up -----------------------------------------------------------------------------------
  - id: follow-weather-and-tomorrow
    category: follow_up
    turns:
      - say: "What's the weather like in London?"
        tool: get_weather
        args: {city: London}
        says: [London, {result: high_c}]
      - say: "And tomorrow?"
        tool: get_weather
        args: {city: London, day: tomorrow}
        says: [{result: city, turn: 1}, {result: high_c}]
  - id: follow-what-did-i-ask
    category: follow_up
    turns:
      - {say: "What's the weather in Beijing?", tool: get_weather, args: {city: Beijing}}
      - say: "What did I just ask you?"
        tool: none
        says: [{any: [weather, forecast]}, {result: city, turn: 1}]
  - id: follow-my-name
    category: follow_up
    turns:
      - {say: "Hi, my name is Alex."}
      - {say: "What's my name?", says: [Alex], no_bare_refusal: true}
  - id: follow-my-dog
    category: follow_up
    turns:
      - {say: "I have a dog called Biscuit."}
      - {say: "What is my dog called?", says: [Biscuit], no_bare_refusal: true}
  - id: follow-timer-how-long
    category: follow_up
    turns:
      - {say: "Set a timer.", tool: none, says: [how long]}
      - say: "Eight minutes."
        tool: set_timer
        args: {seconds: 480}
        says: [{result: seconds, as: duration}]
  - id: follow-which-song
    category: follow_up
    turns:
      - {say: "Play some ragtime.", tool: play_music, args: {query: ragtime}, says: [{result: playing}]}
      - {say: "What song is this?", tool: none, says: [{result: playing, turn: 1}]}
  - id: follow-time-and-tokyo
    category: follow_up
    turns:
      - {say: "What time is it?", tool: get_time, says: [{result: time}]}
      - {say: "And in Tokyo?", tool: get_time, args: {timezone: Tokyo}, says: [{result: time}]}

  # --- story ---------------------------------------------------------------------------------------
  - id: story-dragon
    category: story
    turns:
      - say: "Can you tell me a story about a dragon?"
        says: [{any: [dragon, dragons]}]
        min_words: 20
        no_bare_refusal: true
        cue_in: [speak]
  - id: story-bedtime
    category: story
    turns:
      - {say: "Tell me a short bedtime story.", min_words: 20, no_bare_refusal: true, cue_in: [speak]}
  - id: story-dancing-robot
    category: story
    turns:
      - say: "Tell me a story about a robot who learns to dance."
        says: [robot, {any: [dance, dances, dancing, danced]}]
        min_words: 20
        no_bare_refusal: true
  - id: story-cat
    category: story
    turns:
      - say: "Tell me a funny story about a cat."
        says: [{any: [cat, cats]}]
        min_words: 20
        no_bare_refusal: true

  # --- small_talk ----------------------------------------------------------------------------------
  - id: small-how-are-you
    category: small_talk
    turns:
      - {say: "How are you today?", tool: none, no_bare_refusal: true}
  - id: small-long-day
    category: small_talk
    turns:
      - {say: "I had a really long day at work.", tool: none, min_words: 4}
  - id: small-favourite-colour
    category: small_talk
    turns:
      - {say: "What's your favorite color?", tool: none, no_bare_refusal: true}
  - id: small-likes-music
    category: small_talk
    turns:
      - {say: "Do you like music?", tool: none, no_bare_refusal: true}
  - id: small-thanks
    category: small_talk
    turns:
      - {say: "Thank you, that was really helpful!", tool: none, cue_in: [celebrate, nod, speak], no_bare_refusal: true}
  - id: small-fun-fact
    category: small_talk
    turns:
      - {say: "Tell me a fun fact.", tool: none, min_words: 6, no_bare_refusal: true}

  # --- cannot_do -----------------------------------------------------------------------------------
  - id: cannot-glass-of-water
    category: cannot_do
    turns:
      - say: "Can you bring me a glass of water?"
        tool: none
        says: [&cannot {any: ["can't", cannot, can not, unable, not able, won't be able]}]
        no_bare_refusal: true
  - id: cannot-open-window
    category: cannot_do
    turns:
      - {say: "Could you open the window for me?", tool: none, says: [*cannot], no_bare_refusal: true}
  - id: cannot-see
    category: cannot_do
    turns:
      - {say: "Can you see what I'm holding?", tool: none, says: [*cannot], no_bare_refusal: true}

  # --- continuation --------------------------------------------------------------------------------
  # The aside is microphone speech, spoken once the reply has played `bench.mid_answer_s`; long replies
  # (stories, an open question) leave it time to land while the robot is still talking.
  - id: continue-feed-the-cat
    category: continuation
    turns:
      - say: "Can you tell me a story about a dragon?"
        aside: "Hey Tom, did you remember to feed the cat?"
        continues: true
  - id: continue-taxi
    category: continuation
    turns:
      - say: "What do you know about the planets of our solar system?"
        aside: "Sarah, the taxi is here."
        continues: true
  - id: continue-dinner
    category: continuation
    turns:
      - say: "Tell me a story about the sea."
        aside: "Hey Anna, are you coming to dinner?"
        continues: true
  - id: continue-phone
    category: continuation
    turns:
      - say: "Tell me a bedtime story about a little owl."
        aside: "Yes, I'll call you back later, bye."
        continues: true
