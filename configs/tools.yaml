# Local data behind the dialogue tools: nothing is looked up on a network. The weather tool reports
# typical weather (approximate monthly climate normals, January first), and says so in its result.
tools:
  timezone: Europe/Berlin
  home_city: Berlin            # the weather's city when none is asked for (the answer names it); null: ask
  max_timer_s: 86400
  climate:
    Berlin:
      - {condition: cloudy, high_c: 3, low_c: -2}
      - {condition: cloudy, high_c: 5, low_c: -2}
      - {condition: partly cloudy, high_c: 9, low_c: 1}
      - {condition: partly cloudy, high_c: 15, low_c: 4}
      - {condition: sunny, high_c: 19, low_c: 9}
      - {condition: sunny, high_c: 23, low_c: 12}
      - {condition: sunny, high_c: 25, low_c: 14}
      - {condition: sunny, high_c: 25, low_c: 14}
      - {condition: partly cloudy, high_c: 20, low_c: 10}
      - {condition: cloudy, high_c: 14, low_c: 6}
      - {condition: rainy, high_c: 8, low_c: 2}
      - {condition: cloudy, high_c: 4, low_c: -1}
    London:
      - {condition: rainy, high_c: 8, low_c: 3}
      - {condition: cloudy, high_c: 9, low_c: 3}
      - {condition: cloudy, high_c: 12, low_c: 4}
      - {condition: partly cloudy, high_c: 15, low_c: 6}
      - {condition: partly cloudy, high_c: 18, low_c: 9}
      - {condition: sunny, high_c: 21, low_c: 12}
      - {condition: sunny, high_c: 24, low_c: 14}
      - {condition: sunny, high_c: 23, low_c: 14}
      - {condition: partly cloudy, high_c: 20, low_c: 12}
      - {condition: rainy, high_c: 16, low_c: 9}
      - {condition: rainy, high_c: 11, low_c: 6}
      - {condition: rainy, high_c: 8, low_c: 3}
    Beijing:
      - {condition: sunny, high_c: 2, low_c: -9}
      - {condition: sunny, high_c: 6, low_c: -6}
      - {condition: sunny, high_c: 13, low_c: 0}
      - {condition: windy, high_c: 21, low_c: 8}
      - {condition: sunny, high_c: 27, low_c: 14}
      - {condition: hot, high_c: 31, low_c: 19}
      - {condition: rainy, high_c: 31, low_c: 22}
      - {condition: rainy, high_c: 30, low_c: 21}
      - {condition: sunny, high_c: 26, low_c: 15}
      - {condition: sunny, high_c: 19, low_c: 8}
      - {condition: sunny, high_c: 10, low_c: 0}
      - {condition: sunny, high_c: 3, low_c: -7}
    San Francisco:
      - {condition: rainy, high_c: 14, low_c: 8}
      - {condition: rainy, high_c: 16, low_c: 9}
      - {condition: partly cloudy, high_c: 17, low_c: 9}
      - {condition: partly cloudy, high_c: 18, low_c: 10}
      - {condition: foggy, high_c: 19, low_c: 11}
      - {condition: foggy, high_c: 21, low_c: 12}
      - {condition: foggy, high_c: 21, low_c: 13}
      - {condition: foggy, high_c: 22, low_c: 13}
      - {condition: sunny, high_c: 23, low_c: 13}
      - {condition: sunny, high_c: 22, low_c: 12}
      - {condition: partly cloudy, high_c: 18, low_c: 10}
      - {condition: rainy, high_c: 14, low_c: 8}
  music:
    - {title: Gymnopédie No. 1, artist: Erik Satie, genre: classical}
    - {title: Clair de Lune, artist: Claude Debussy, genre: classical}
    - {title: The Entertainer, artist: Scott Joplin, genre: ragtime}
    - {title: Maple Leaf Rag, artist: Scott Joplin, genre: ragtime}
    - {title: Canon in D, artist: Johann Pachelbel, genre: classical}
